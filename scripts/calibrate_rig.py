#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.calibrate_rig (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

from rotorfmu_scenarios import calibrate_rig

if __name__ == "__main__":
    calibrate_rig.main()
