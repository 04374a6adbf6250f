"""Cost of the contact and solver options on ALMA lying limp on the ground after random falls.

For each variant of the shipped settings: raw mujoco.batch physics steps per second, relative to
the shipped settings in the same run, plus a fidelity check over a 2 s fall from the same starts:
instability warnings, deepest ground penetration, and the spread of final base heights against
the shipped settings.
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np
from mujoco.batch import Batch

from benchmarks.common import fallen_states
from legged_fall.sim.batched import INSTABILITY_WARNINGS
from legged_fall.sim.model import build_spec

VARIANTS = {
    "shipped (pyramidal, condim 3, Newton, impratio 30)": {},
    "link-on-link contacts soft (MuJoCo's default)": {"link_contacts": ((0.9, 0.95, 0.001, 0.5, 2), (0.02, 1.0))},
    "link-on-link contacts rigid at damping ratio 1": {"link_contacts": ((0.99, 0.999, 0.001, 0.5, 2), (0.02, 1.0))},
    "impratio 1": {"impratio": 1.0},
    "impratio 10": {"impratio": 10.0},
    "elliptic cone": {"cone": mujoco.mjtCone.mjCONE_ELLIPTIC},
    "condim 6 everywhere": {"condim": 6},
    "Euler integrator": {"integrator": mujoco.mjtIntegrator.mjINT_EULER},
    "CG solver": {"solver": mujoco.mjtSolver.mjSOL_CG},
    "robot-ground contacts only (no self-collision)": {"no_self_collision": True},
    "legs do not touch each other": {"no_leg_leg": True},
    "stiffer ground contacts (solref 0.01 1)": {"solref": (0.01, 1.0)},
    "Newton iterations capped at 10": {"iterations": 10},
    "line-search iterations capped at 5": {"ls_iterations": 5},
}


def variant_model(opts: dict) -> mujoco.MjModel:
    spec = build_spec()
    for key in ("cone", "integrator", "solver", "iterations", "ls_iterations", "impratio"):
        if key in opts:
            setattr(spec.option, key, opts[key])
    for geom in spec.geoms:
        if "condim" in opts:
            geom.condim = opts["condim"]
        if "solref" in opts and geom.name == "ground":
            geom.solref = opts["solref"]
        if "link_contacts" in opts and geom.name != "ground":
            geom.solimp, geom.solref = opts["link_contacts"]
        if opts.get("no_leg_leg") and geom.contype == 2:
            geom.conaffinity = 1 | 4 | 8
        if opts.get("no_self_collision") and geom.name != "ground":
            geom.conaffinity = 1 if geom.contype else 0
            geom.contype = 2 if geom.contype else 0
    # the deepest robot-ground penetration, as the last sensordata entry
    spec.add_sensor(name="deepest", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=mujoco.mjtObj.mjOBJ_GEOM,
                    objname="ground", reftype=mujoco.mjtObj.mjOBJ_XBODY, refname="base",
                    intprm=[1 << int(mujoco.mjtConDataField.mjCONDATA_DIST), 1, 1])
    return spec.compile()


def rate(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray, nthread: int, nstep: int) -> float:
    batch = Batch(model, nsim=len(qpos), nthread=nthread)
    batch.bind("qpos")[:] = qpos
    batch.bind("qvel")[:] = qvel
    batch.forward()
    batch.step(nstep=5)
    t0 = time.perf_counter()
    for _ in range(nstep):
        batch.step()
    return len(qpos) * nstep / (time.perf_counter() - t0)


def fall(model: mujoco.MjModel, qpos: np.ndarray, nthread: int) -> tuple[int, float, np.ndarray]:
    """Drop from the given poses for 2 s: (instability warnings, deepest penetration, final base z)."""
    batch = Batch(model, nsim=len(qpos), nthread=nthread)
    batch.bind("qpos")[:] = qpos
    batch.forward()
    deepest, dist = 0.0, batch.bind("sensordata")[:, -1]
    for _ in range(400):
        batch.step()
        deepest = min(deepest, float(dist.min()))
    warnings = int(batch.warning[:, INSTABILITY_WARNINGS, 1].sum())
    return warnings, -deepest, batch.bind("qpos")[:, 2].copy()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--num_envs", type=int, default=1024)
    parser.add_argument("--nthread", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--steps", type=int, default=100)
    args = parser.parse_args()
    qpos, qvel = fallen_states(args.num_envs)
    drop = qpos.copy()
    drop[:, 2] += 0.6  # the same robots lifted 0.6 m and dropped, for the fidelity check
    base_rate, base_z = None, None
    print(f"N={args.num_envs} nthread={args.nthread}")
    print(f"{'variant':<52} {'steps/s':>10} {'rel':>6} {'warn':>5} {'pen mm':>7} {'dz mm':>7}")
    for name, opts in VARIANTS.items():
        model = variant_model(opts)
        r = rate(model, qpos, qvel, args.nthread, args.steps)
        warnings, pen, z = fall(model, drop, args.nthread)
        base_rate = base_rate or r
        base_z = z if base_z is None else base_z
        dz = 1000 * float(np.median(np.abs(z - base_z)))
        print(f"{name:<52} {r:>10,.0f} {r / base_rate:>6.2f} {warnings:>5d} {1000 * pen:>7.1f} {dz:>7.1f}")


if __name__ == "__main__":
    main()
