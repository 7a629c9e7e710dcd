"""The paper's user study (Table 3) reproduced in MuJoCo: simulated operators, each drawn from
distributions fixed from the motor-control literature (:mod:`~hapsuit.study.operators`), watch the
MuJoCo scene and teleoperate Baxter through the whole chain (:mod:`~hapsuit.study.trial`): the
paper's pick-and-place, and hand-to-hand passing."""

#: The tasks: ``pick-place`` (the paper's Table 3) and ``pass`` (hand-to-hand passing).
TASKS = ("pick-place", "pass")
