"""The Python side of rotorfmu: the rig's experiments in libcosim and the project's own master
(rig_scenarios, the main job), the thesis scenarios (scenario_*), the Dask sweeps (sweep,
recovery_map), the regression references (make_reference), the long runs (long_run) and the
SLICOT H-infinity reference (hinf_reference). The scripts in scripts/ are their entry points.

The modules read the checkout they live in (configs/, target/fmu/, target/ssp/, target/release/),
so the package is installed editable from it (scripts/setup-venv: `pip install -e python/`).
"""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # the checkout: python/rotorfmu_scenarios/__init__.py
