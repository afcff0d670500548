"""Closed-loop vehicle steps per second per core of RotorPy 3.0's `BatchedMultirotor` (RK4 on
torch tensors, CPU, 1 000 vehicles) with its `BatchedSE3Control`, hovering, stepped at 1 kHz
like the mission's truth model, on one torch thread: the comparison of benches/README.md
("Throughput of the studies against RotorPy").

    python3 -m venv /tmp/rpenv
    /tmp/rpenv/bin/pip install -r benches/scripts/requirements-rotorpy.txt -r benches/scripts/requirements-rotorpy-batched.txt
    /tmp/rpenv/bin/python benches/scripts/rotorpy_batched_throughput.py [steps] [vehicles]

Prints one line: vehicles × steps, wall time, vehicle-steps per second on one core.
"""
import sys
import time

import torch

from rotorpy.controllers.quadrotor_control import BatchedSE3Control
from rotorpy.vehicles.crazyflie_params import quad_params
from rotorpy.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams


def main() -> None:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    torch.set_num_threads(1)
    device = torch.device("cpu")
    params = BatchedMultirotorParams([quad_params] * n, n, device)
    hover = float(quad_params["rotor_speed_max"]) * 0.5
    zeros = torch.zeros(n, 3, dtype=torch.double)
    state = {
        "x": zeros.clone(),
        "v": zeros.clone(),
        "q": torch.tensor([0.0, 0.0, 0.0, 1.0], dtype=torch.double).repeat(n, 1),
        "w": zeros.clone(),
        "wind": zeros.clone(),
        "rotor_speeds": torch.full((n, 4), hover, dtype=torch.double),
    }
    vehicle = BatchedMultirotor(params, n, state, device, integrator="rk4")
    controller = BatchedSE3Control(params, n, device)
    flat = {
        "x": zeros.clone(),
        "x_dot": zeros.clone(),
        "x_ddot": zeros.clone(),
        "x_dddot": zeros.clone(),
        "x_ddddot": zeros.clone(),
        "yaw": torch.zeros(n, dtype=torch.double),
        "yaw_dot": torch.zeros(n, dtype=torch.double),
        "yaw_ddot": torch.zeros(n, dtype=torch.double),
    }
    dt = 0.001
    started = time.perf_counter()
    for k in range(steps):
        command = controller.update(k * dt, state, flat)
        state = vehicle.step(state, command, dt)
    wall = time.perf_counter() - started
    print(
        f"rotorpy BatchedMultirotor (rk4, cpu) + BatchedSE3Control: {n} vehicles x {steps} steps in {wall:.2f} s: "
        f"{n * steps / wall:.0f} vehicle-steps/s (one torch thread)"
    )


if __name__ == "__main__":
    main()
