"""Install legged_fall, its rsl-rl-lib extensions and the ALMA asset."""

from setuptools import find_packages, setup

setup(
    name="legged_fall",
    version="0.1.0",
    description="Learning arm-assisted fall damage reduction and recovery for legged mobile manipulators",
    python_requires=">=3.10",
    packages=find_packages(include=["legged_fall*", "rsl_rl_ext*", "resources*"]),
    package_data={"resources": ["robots/*/*.xml", "actuator_nets/*"]},
    install_requires=[
        # torch: install the CPU build first (pip install torch==2.13.0) or a plain requirement pulls CUDA
        "torch>=2.3",
        "rsl-rl-lib>=5.0,<6",
        # every committed figure was measured on 4.1.0; 4.2.0 resolves the contacts differently (the arm pressed on
        # the robot no longer comes to rest in tests/test_closed_loop.py; the shipped policy's peak joint force on
        # 512 falls moves from 10159 to 9693 N): a new version is adopted with its figures re-measured
        "mujoco==4.1.0",
        "numpy",
        "pyyaml",
        "tensorboard",
        "tqdm",  # evaluation progress bar
        "matplotlib",  # evaluation and actuator-network plots
        "onnx",  # policy export
        "onnxruntime",  # play.py checks the exported ONNX policy against the loaded one
        "onnxscript",  # torch.onnx's exporter needs it
        "imageio",  # play.py --video: MP4 through the ffmpeg binary that imageio-ffmpeg ships
        "imageio-ffmpeg",
    ],
    extras_require={"test": ["pytest", "ruff"]},
)
