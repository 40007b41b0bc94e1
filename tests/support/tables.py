"""Symbolic DH tables shared by the symbolic tests and benchmarks/bench_symbolic.py: a 3-DOF arm
with every dynamics parameter a name (RRP, both DH conventions), and the notes' Puma with named
lengths."""

#: three joints (R, R, P) with symbolic lengths, masses, centres of mass and inertias
THREE = {
    "gravity": [0, 0, "-g"],
    "joints": [
        {
            "type": "revolute",
            "alpha": "alpha1",
            "d": "d1",
            "mass": "m1",
            "com": [0, "c1y", 0],
            "inertia": {"ixx": "i1", "iyy": "i1", "izz": "i1"},
        },
        {
            "type": "revolute",
            "a": "a2",
            "mass": "m2",
            "com": ["-a2/2", 0, 0],
            "inertia": {"ixx": "j2", "iyy": "k2", "izz": "k2"},
        },
        {"type": "prismatic", "theta": "phi3", "a": "a3", "mass": "m3", "com": [0, 0, "c3z"]},
    ],
}

#: the notes' PUMA 560 kinematics with named lengths (angles in degrees)
PUMA = {
    "units": {"angle": "deg"},
    "joints": [
        {"type": "revolute", "alpha": 90, "d": "d1"},
        {"type": "revolute", "a": "a2", "d": "-d2"},
        {"type": "revolute", "alpha": -90},
        {"type": "revolute", "alpha": 90, "d": "d4"},
        {"type": "revolute", "alpha": -90},
        {"type": "revolute", "d": "d6"},
    ],
}
