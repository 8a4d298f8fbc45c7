#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.hinf_reference (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

from rotorfmu_scenarios import hinf_reference

if __name__ == "__main__":
    hinf_reference.main()
