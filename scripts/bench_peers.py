#!/usr/bin/env python3
"""Runs rotorfmu_scenarios.bench_peers (python/, installed into .venv by scripts/setup-venv); --help
says what it does."""

from rotorfmu_scenarios import bench_peers

if __name__ == "__main__":
    bench_peers.main()
