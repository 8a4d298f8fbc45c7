#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.simulate_rig (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

from rotorfmu_scenarios import simulate_rig

if __name__ == "__main__":
    simulate_rig.main()
