"""Programming by demonstration: teleoperation recordings → demonstrations cut into phases →
movement primitives per phase (a skill) → the skill played for new object and target positions
through the robot back ends. Formats: spec/pbd.md.

- :mod:`hapsuit.pbd.demos`: a demonstration, its phases and its file (``hapsuit-pbd-demo/1``).
- :mod:`hapsuit.pbd.segment`: the phases from the gripper's opening and force.
- :mod:`hapsuit.pbd.extract`: demonstrations from MCAP recordings.
- :mod:`hapsuit.pbd.skill`: DMPs per phase (PyPI ``movement-primitives``) and the skill file.
- :mod:`hapsuit.pbd.execute`: a skill played on a robot back end through CLIK.
- :mod:`hapsuit.pbd.operated`, :mod:`hapsuit.pbd.scripted`: demonstrations in MuJoCo, by simulated
  operators through the whole chain or scripted; :mod:`hapsuit.pbd.evaluate`: the evaluation.
"""

#: The phases of a pick-and-place, in order.
PHASES = ("approach", "grasp", "transport", "release", "retreat")
#: The frame each phase's hand path is expressed in (task parameters, spec/pbd.md).
PHASE_FRAME = {"approach": "object", "grasp": "object", "transport": "target", "release": "target",
               "retreat": "target"}
#: Who makes ``hapsuit pbd evaluate``'s demonstrations (the first is the default): simulated
#: operators through suit → live pipeline → MuJoCo robot, or the robot scripted through waypoints.
DEMO_SOURCES = ("operator", "scripted")
