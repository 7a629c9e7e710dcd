"""The paper's user study (Table 3) reproduced in MuJoCo: simulated operators, each drawn from
distributions fixed from the motor-control literature (:mod:`~hapsuit.study.operators`), watch the
MuJoCo scene and teleoperate Baxter through the whole chain (:mod:`~hapsuit.study.trial`)."""
