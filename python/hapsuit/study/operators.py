"""Who the simulated operators are: each trial's operator drawn from distributions fixed from the
motor-control literature before any trial was run, never tuned to a completion time.

- Movement time follows Fitts' law in Shannon's form, MT = a + b·log2(D/W + 1) (Fitts 1954;
  MacKenzie 1992, *Human–Computer Interaction* 7:91–139: for arm and hand aiming, a ≈ 0–0.2 s and
  b ≈ 0.1–0.2 s/bit): ``fitts_a_s`` and ``fitts_b_s_per_bit`` drawn uniformly in those ranges;
  D is the distance the operator sees the gripper must go, W the width of the target they aim at.
- Visual feedback delay, the time before what the eyes see steers the hand: 100–200 ms (Keele &
  Posner 1968, *J. Exp. Psychol.* 77:155–158, ≈190–260 ms for a full correction; Saunders & Knill
  2003, *Exp. Brain Res.* 152:341–352, ≈110–150 ms for online corrections): uniform 0.10–0.20 s.
- Simple visual reaction time (to a prompt, to the gripper's state): mean ≈ 230–280 ms over adults
  (Woods et al. 2015, *Front. Hum. Neurosci.* 9:131): normal, 0.25 s ± 0.03 s, clipped to
  0.18–0.35 s.
- Seeing where the gripper must go: the operator judges the offset between two things in view
  (the gripper and the object, the object and its target), each glance with an error of a Weber
  fraction of that offset (3–6 %, the Weber fraction of judged visual extent and distance; e.g.
  Teghtsoonian 1971, *Psychol. Rev.* 78:71–80) and a floor across the line of sight of 1–3 mm
  (relative alignment near the fovea is far finer than absolute position), 2–3× that in depth
  (the robot's x, away from the operator; depth from stereo and perspective is the weaker cue,
  e.g. Johnston 1991, *Vision Res.* 31:1351–1360), drawn per operator.
- Body size and the suit's mounting come from the simulated subject of the seed
  (hapsuit-sim's ``SubjectBody::random``: upper arm 0.26–0.34 m, forearm 0.22–0.29 m, hand
  0.16–0.21 m, shoulders 0.32–0.42 m; each sensor at a uniformly random orientation on its segment).
- The operator does not know the robot's motion scale: they start assuming 1:1 and learn it from
  what they see each movement do (a visuomotor gain adapts within a few movements; Krakauer et al.
  2000, *J. Neurosci.* 20:8916–8924).
- Giving up: after ``GIVE_UP_S`` (3× the paper's mean completion time, our choice; a trial that
  reaches it is a failure).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

#: The operator gives up the task after this long [s].
GIVE_UP_S = 200.0


@dataclass(frozen=True)
class Operator:
    """One simulated operator."""

    seed: int
    fitts_a_s: float
    fitts_b_s_per_bit: float
    visual_delay_s: float
    reaction_s: float
    sigma_across_m: float
    sigma_depth_m: float
    weber_fraction: float
    heading_rad: float

    def movement_time_s(self, distance_m: float, width_m: float) -> float:
        """Fitts' law (Shannon form): the time of one aimed movement over ``distance_m`` to a target
        ``width_m`` wide."""
        return self.fitts_a_s + self.fitts_b_s_per_bit * float(np.log2(distance_m / width_m + 1.0))

    def as_dict(self) -> dict:
        return asdict(self)


def draw_operator(seed: int) -> Operator:
    """The operator of a trial: every figure from the distributions above, from ``seed``."""
    rng = np.random.default_rng(seed)
    across = rng.uniform(0.001, 0.003)
    return Operator(
        seed=seed,
        fitts_a_s=float(rng.uniform(0.0, 0.2)),
        fitts_b_s_per_bit=float(rng.uniform(0.1, 0.2)),
        visual_delay_s=float(rng.uniform(0.10, 0.20)),
        reaction_s=float(np.clip(rng.normal(0.25, 0.03), 0.18, 0.35)),
        sigma_across_m=float(across),
        sigma_depth_m=float(across * rng.uniform(2.0, 3.0)),
        weber_fraction=float(rng.uniform(0.03, 0.06)),
        heading_rad=float(rng.uniform(-np.pi, np.pi)),
    )
