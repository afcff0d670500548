#!/usr/bin/env python3
"""Golden open-loop traces of the paper drone from RotorPy, for quad-dynamics/tests/quad_dynamics/rotorpy_golden_traces.rs.

Run by hand (not part of any build), from anywhere:

    python3 -m venv /tmp/rotorpy-venv
    /tmp/rotorpy-venv/bin/pip install -r quad-dynamics/scripts/requirements.txt   # rotorpy==3.0.0
    /tmp/rotorpy-venv/bin/python quad-dynamics/scripts/rotorpy_golden.py

What it does
------------
* Reads `QuadParams::paper_drone()` from quad-dynamics/src/params.rs (the one place the values
  live; PAPER below is filled from it) and configures RotorPy 3.0.0's `Multirotor` with them:
  k_eta = k_T, k_m = k_Q, the crate's rotor layout and spin directions (PX4 quad-X order),
  tau_m = the 40 ms spin-up constant (RotorPy has one motor constant; the crate's 70 ms spin-down
  default cannot be expressed, so the Rust side sets spin-down = spin-up), c_D = parasitic drag,
  k_d = rotor drag, k_z = rotor inflow drag, k_h = k_flap = 0.
* Integrates RotorPy's own state derivative `Multirotor._s_dot_fn` with classic RK4 at 1 kHz,
  renormalising the quaternion and clipping the rotor speeds after each step: the crate's
  integrator. (RotorPy's `step` uses scipy's adaptive solve_ivp; the script also runs that with
  DOP853 at rtol = atol = 1e-12 and prints how far it is from the RK4 trace, i.e. how far the
  golden traces are from RotorPy's exact solution.)
* Five 3 s open-loop profiles (rotor speed commands updated every 10 ms and held), drag off
  (`aero=False`) and drag on (`aero=True`, constant wind WIND_ON in the state), plus one drag-on run
  with a non-zero k_z, written to quad-dynamics/tests/data/rotorpy_<profile>_<drag>.csv every 10 ms
  with repr (round-trip) floats. Row k holds the state at t_k and the command held over
  [t_k, t_k + 10 ms). The parameters used go to rotorpy_params.csv.
"""

import importlib.metadata
import math
import os
import re
import sys

import numpy as np
from rotorpy.vehicles.multirotor import Multirotor

ROTORPY_VERSION = "3.0.0"
HERE = os.path.dirname(os.path.abspath(__file__))
CRATE = os.path.dirname(HERE)
PARAMS_RS = os.path.join(CRATE, "src", "params.rs")
OUT = os.path.join(CRATE, "tests", "data")

DT_PHYSICS = 1e-3  # RK4 step [s], = QuadParams::max_step
SUBSTEPS = 10  # physics steps per command / output row (10 ms)
DURATION = 3.0  # [s]
WIND_ON = np.array([3.0, 4.0, 0.5])  # constant wind for the drag-on runs [m/s], world
K_Z_VARIANT = 2.32e-4  # RotorPy Hummingbird k_z, for the one run that exercises the inflow term


def paper_drone():
    """The fields of QuadParams::paper_drone() as floats (lists for arrays), parsed from params.rs."""
    src = open(PARAMS_RS, encoding="utf-8").read()
    body = re.search(r"pub const fn paper_drone\(\) -> Self \{\s*Self \{(.*?)\n\s*\}\s*\n\s*\}", src, re.S)
    if body is None:
        sys.exit("cannot find paper_drone() in " + PARAMS_RS)
    fields = {}
    for name, value in re.findall(r"(\w+):\s*([^,\n\[]+|\[[^\]]*\]),", body.group(1)):
        value = value.strip()
        if value.startswith("["):
            fields[name] = [float(v) for v in value.strip("[]").split(",")]
        else:
            try:
                fields[name] = float(value)
            except ValueError:
                fields[name] = value  # an enum variant
    return fields


PAPER = paper_drone()
# What RotorPy cannot be told: it hard-codes g = 9.81 and uses the ‖v‖ C v parasitic law.
assert PAPER["gravity"] == 9.81, "RotorPy's Multirotor hard-codes g = 9.81"
assert PAPER["parasitic_drag_law"] == "ParasiticDragLaw::SpeedScaled", "RotorPy uses -|v| C v"


def rotorpy_params(drag_on, k_z):
    """RotorPy quad_params for the paper drone, rotors in the crate's order (mixer.rs)."""
    a = PAPER["arm_length"] * math.sqrt(0.5)  # = arm · FRAC_1_SQRT_2, as in mixer.rs
    assert math.sqrt(0.5) == 0.7071067811865476
    ixx, iyy, izz = PAPER["inertia"]
    cdx, cdy, cdz = PAPER["parasitic_drag"] if drag_on else (0.0, 0.0, 0.0)
    return {
        "mass": PAPER["mass"],
        "Ixx": ixx, "Iyy": iyy, "Izz": izz, "Ixy": 0.0, "Iyz": 0.0, "Ixz": 0.0,
        "num_rotors": 4,
        "rotor_radius": 0.1016,
        # 0 front right, 1 rear left (counter-clockwise: yaw reaction −k_Q ω²), 2 front left,
        # 3 rear right (clockwise: +k_Q ω²).
        "rotor_pos": {
            "r0": np.array([a, -a, 0.0]),
            "r1": np.array([-a, a, 0.0]),
            "r2": np.array([a, a, 0.0]),
            "r3": np.array([-a, -a, 0.0]),
        },
        "rotor_directions": np.array([-1.0, -1.0, 1.0, 1.0]),
        "rI": np.zeros(3),
        "c_Dx": cdx, "c_Dy": cdy, "c_Dz": cdz,
        "k_eta": PAPER["thrust_coefficient"],
        "k_m": PAPER["torque_coefficient"],
        "k_d": PAPER["rotor_drag"] if drag_on else 0.0,
        "k_z": k_z if drag_on else 0.0,
        "k_h": 0.0,
        "k_flap": 0.0,
        "tau_m": PAPER["motor_time_constant_up"],
        "rotor_speed_min": PAPER["rotor_speed_min"],
        "rotor_speed_max": PAPER["rotor_speed_max"],
        "motor_noise_std": 0.0,
    }


def hover_speed():
    return math.sqrt(PAPER["mass"] * PAPER["gravity"] / (4.0 * PAPER["thrust_coefficient"]))


def command(profile, t):
    """Rotor speed commands [rad/s] held over [t, t + 10 ms)."""
    wh = hover_speed()
    if profile == "hover":
        d = np.zeros(4)
    elif profile == "roll_doublet":
        # +roll torque: rotors 1, 2 up, 0, 3 down (mixer.rs), then the opposite.
        shape = np.array([-1.0, 1.0, 1.0, -1.0])
        if 0.5 <= t < 0.75:
            d = 30.0 * shape
        elif 0.75 <= t < 1.0:
            d = -30.0 * shape
        else:
            d = np.zeros(4)
    elif profile == "yaw_step":
        # +yaw torque: clockwise rotors 2, 3 up, counter-clockwise 0, 1 down.
        d = 40.0 * np.array([-1.0, -1.0, 1.0, 1.0]) if t >= 0.5 else np.zeros(4)
    elif profile == "collective_step":
        d = np.full(4, 50.0) if t >= 0.5 else np.zeros(4)
    elif profile == "sines":
        f = np.array([1.0, 1.7, 2.3, 3.1])
        phase = np.array([0.0, 0.5, 1.0, 1.5])
        d = 20.0 * np.sin(2.0 * math.pi * f * t + phase)
    else:
        raise ValueError(profile)
    return wh + d


PROFILES = ["hover", "roll_doublet", "yaw_step", "collective_step", "sines"]


def initial_state(wind):
    return {
        "x": np.zeros(3),
        "v": np.zeros(3),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.array(wind, dtype=float),
        "rotor_speeds": np.full(4, hover_speed()),
    }


def rk4_step(vehicle, s, cmd, h):
    f = lambda y: vehicle._s_dot_fn(0.0, y, cmd)  # autonomous for held commands
    k1 = f(s)
    k2 = f(s + 0.5 * h * k1)
    k3 = f(s + 0.5 * h * k2)
    k4 = f(s + h * k3)
    s = s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    s[6:10] /= np.linalg.norm(s[6:10])
    s[16:20] = np.clip(s[16:20], vehicle.rotor_speed_min, vehicle.rotor_speed_max)
    return s


def run(profile, drag_on, k_z=0.0, method="rk4"):
    params = rotorpy_params(drag_on, k_z)
    wind = WIND_ON if drag_on else np.zeros(3)
    kwargs = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-12}
    vehicle = Multirotor(params, initial_state=initial_state(wind), aero=drag_on, integrator_kwargs=kwargs)
    state = initial_state(wind)
    s = Multirotor._pack_state(state)
    rows = []
    n_rows = int(round(DURATION / (SUBSTEPS * DT_PHYSICS)))
    for k in range(n_rows + 1):
        t = k * SUBSTEPS * DT_PHYSICS
        cmd = np.clip(command(profile, t), vehicle.rotor_speed_min, vehicle.rotor_speed_max)
        rows.append((t, cmd.copy(), s.copy()))
        if k == n_rows:
            break
        for _ in range(SUBSTEPS):
            if method == "rk4":
                s = rk4_step(vehicle, s, cmd, DT_PHYSICS)
            else:
                st = vehicle.step(Multirotor._unpack_state(s), {"cmd_motor_speeds": cmd}, DT_PHYSICS)
                s = Multirotor._pack_state(st)
    return rows


COLUMNS = (["t"] + [f"cmd{i}" for i in range(4)] + ["px", "py", "pz", "vx", "vy", "vz", "qx", "qy", "qz", "qw",
           "wx", "wy", "wz"] + [f"rotor{i}" for i in range(4)])


def write(name, rows):
    path = os.path.join(OUT, f"rotorpy_{name}.csv")
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(COLUMNS) + "\n")
        for t, cmd, s in rows:
            values = [t] + list(cmd) + list(s[0:13]) + list(s[16:20])
            f.write(",".join(repr(float(v)) for v in values) + "\n")
    return os.path.getsize(path)


def main():
    installed = importlib.metadata.version("rotorpy")
    if installed != ROTORPY_VERSION:
        sys.exit(f"needs rotorpy=={ROTORPY_VERSION}, found {installed}")
    os.makedirs(OUT, exist_ok=True)
    total = 0
    runs = [(p, d, 0.0) for p in PROFILES for d in (False, True)] + [("sines", True, K_Z_VARIANT)]
    for profile, drag_on, k_z in runs:
        name = f"{profile}_{'drag_on' if drag_on else 'drag_off'}" + ("_kz" if k_z else "")
        rows = run(profile, drag_on, k_z)
        total += write(name, rows)
        ref = run(profile, drag_on, k_z, method="dop853")
        dw = max(np.max(np.abs(a[2][10:13] - b[2][10:13])) for a, b in zip(rows, ref))
        dp = max(np.max(np.abs(a[2][0:3] - b[2][0:3])) for a, b in zip(rows, ref))
        last = rows[-1][2]
        print(f"{name:28s} RK4 vs DOP853(1e-12): |dw| {dw:.2e} rad/s, |dp| {dp:.2e} m; "
              f"final yaw rate {last[12]:+.4f} rad/s")
    with open(os.path.join(OUT, "rotorpy_params.csv"), "w", encoding="utf-8") as f:
        f.write("name,value\n")
        for key in ["mass", "gravity", "arm_length", "thrust_coefficient", "torque_coefficient",
                    "rotor_speed_min", "rotor_speed_max", "motor_time_constant_up", "rotor_drag",
                    "max_step"]:
            f.write(f"{key},{PAPER[key]!r}\n")
        for i, v in enumerate(PAPER["inertia"]):
            f.write(f"inertia{i},{v!r}\n")
        for i, v in enumerate(PAPER["parasitic_drag"]):
            f.write(f"parasitic_drag{i},{v!r}\n")
        for i, v in enumerate(WIND_ON):
            f.write(f"wind_on{i},{float(v)!r}\n")
        f.write(f"rotor_inflow_drag_kz_variant,{K_Z_VARIANT!r}\n")
    print(f"wrote {len(runs)} traces, {total / 1e6:.2f} MB, to {OUT}")


if __name__ == "__main__":
    main()
