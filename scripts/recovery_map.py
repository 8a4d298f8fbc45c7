#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.recovery_map (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

import sys

from rotorfmu_scenarios import recovery_map

if __name__ == "__main__":
    sys.exit(recovery_map.main())
