"""Closed-loop vehicle steps per second of RotorPy on one core, for the comparison in
benches/README.md ("Throughput against RotorPy").

RotorPy 3.0's `Multirotor` (its reference simulator: scipy `solve_ivp` per step) with its
`SE3Control` geometric controller hovering, stepped at 1 kHz like the mission's truth model;
every step is one vehicle step with its controller, as the mission counts them.

    python3 -m venv /tmp/rpenv && /tmp/rpenv/bin/pip install -r benches/scripts/requirements-rotorpy.txt
    /tmp/rpenv/bin/python benches/scripts/rotorpy_throughput.py [seconds]

Prints one line: steps, wall time, steps per second.
"""
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from rotorpy.controllers.quadrotor_control import SE3Control  # noqa: E402
from rotorpy.trajectories.hover_traj import HoverTraj  # noqa: E402
from rotorpy.vehicles.crazyflie_params import quad_params  # noqa: E402
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402


def main() -> None:
    simulated = float(sys.argv[1]) if len(sys.argv) > 1 else 5.0
    dt = 0.001
    vehicle = Multirotor(quad_params)
    controller = SE3Control(quad_params)
    trajectory = HoverTraj()
    state = vehicle.initial_state
    steps = int(round(simulated / dt))
    started = time.perf_counter()
    for k in range(steps):
        t = k * dt
        flat = trajectory.update(t)
        command = controller.update(t, state, flat)
        state = vehicle.step(state, command, dt)
    wall = time.perf_counter() - started
    print(f"rotorpy Multirotor + SE3Control: {steps} steps in {wall:.2f} s: {steps / wall:.0f} vehicle-steps/s (one core)")


if __name__ == "__main__":
    main()
