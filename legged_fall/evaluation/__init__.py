"""The paper's fall-damage and recovery evaluation: controllers, per-step metrics, summaries and plots."""
