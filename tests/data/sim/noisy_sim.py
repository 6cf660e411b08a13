"""A stand-in for a simulator that prints when imported (tests/test_sim.py)."""

import os

print("noisy_sim: the simulator's banner")
os.write(1, b"noisy_sim: a banner from C (fd 1)\n")
