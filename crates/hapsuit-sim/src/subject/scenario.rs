//! What the subject does: the warm-up of the calibration protocol and the tasks
//! (`reach | circle | mixed | fast`). Every motion is smooth (sinusoids, minimum-jerk moves) and
//! given in joint angles, so it stays inside the arm model's range and away from |θ2| = π/2.
//! Amplitudes and frequencies are chosen so that reach, circle and mixed stay within the paper's
//! ±250 °/s and ±2 g, and fast does not.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::str::FromStr;

use nalgebra::Vector3;
use rand::RngExt;

use super::body::BodyState;
use super::motion::{min_jerk, Sines, Waypoints};

/// The task after the calibration protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scenario {
    /// Reaching: rest-to-rest minimum-jerk moves to random targets.
    Reach,
    /// Drawing circles with both wrists.
    Circle,
    /// Everyday motion: random sinusoids on every joint.
    Mixed,
    /// Fast moves that exceed ±250 °/s and ±2 g.
    Fast,
}

impl Scenario {
    pub const ALL: [Scenario; 4] = [Scenario::Reach, Scenario::Circle, Scenario::Mixed, Scenario::Fast];

    pub fn name(self) -> &'static str {
        match self {
            Scenario::Reach => "reach",
            Scenario::Circle => "circle",
            Scenario::Mixed => "mixed",
            Scenario::Fast => "fast",
        }
    }
}

impl FromStr for Scenario {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Scenario::ALL.into_iter().find(|c| c.name() == s).ok_or_else(|| format!("unknown scenario '{s}' (expected reach, circle, mixed or fast)"))
    }
}

/// θ1 is abduction on the left and adduction on the right (SPEC.md): a motion written in
/// abduction is mirrored for the right arm.
fn mirror(q: [f64; 7], right: bool) -> [f64; 7] {
    let mut q = q;
    if right {
        q[0] = -q[0];
        q[1] = -q[1];
    }
    q
}

/// One joint-space motion per arm plus the trunk's, as functions of time in the stage [s].
#[derive(Clone, Debug)]
pub struct ArmsAndTrunk {
    /// Per arm (left, right), per joint: offset + sines (or waypoints).
    joints: [[Joint; 7]; 2],
    heading_rad: f64,
    heading_sines: Sines,
    /// A full turn (or none) of the trunk over `turn_s` seconds, minimum-jerk.
    turn_rad: f64,
    turn_s: f64,
    pitch: Sines,
    roll: Sines,
    sway: [Sines; 3],
    p0_m: Vector3<f64>,
    /// Fade the motion in and out over this long at both ends of [0, duration] (0: none) [s].
    envelope_s: f64,
    duration_s: f64,
}

#[derive(Clone, Debug)]
enum Joint {
    Sines(f64, Sines),
    Waypoints(Waypoints),
}

impl Joint {
    fn at(&self, t: f64) -> f64 {
        match self {
            Joint::Sines(c, s) => c + s.at(t),
            Joint::Waypoints(w) => w.at(t),
        }
    }
}

/// Rest-to-rest moves of every joint to random reaching targets, each taking `move_s` and followed
/// by a hold of `hold_s` (ranges [s]); the first target is the F-pose the task starts from.
fn moves<R: rand::Rng>(rng: &mut R, duration_s: f64, move_s: (f64, f64), hold_s: (f64, f64)) -> [[Joint; 7]; 2] {
    let ranges = [(-0.15, 0.9), (-0.7, 0.7), (0.0, 1.75), (0.15, 1.9), (-1.0, 1.0), (-0.7, 0.7), (-0.35, 0.35)];
    std::array::from_fn(|_| {
        // The instants at which a move starts and ends (one schedule for the whole arm).
        let mut spans = vec![(0.0, 0.0)];
        while spans.last().unwrap().1 < duration_s {
            let end = spans.last().unwrap().1;
            let start = end + if hold_s.1 > 0.0 { rng.random_range(hold_s.0..hold_s.1) } else { 0.0 };
            spans.push((start, start + rng.random_range(move_s.0..move_s.1)));
        }
        std::array::from_fn(|j| {
            let mut value = if j == 2 { FRAC_PI_2 } else { 0.0 };
            let mut points = vec![(0.0, value)];
            for (start, end) in spans.iter().skip(1) {
                if *start > points.last().unwrap().0 {
                    points.push((*start, value));
                }
                value = rng.random_range(ranges[j].0..ranges[j].1);
                points.push((*end, value));
            }
            Joint::Waypoints(Waypoints { points })
        })
    })
}

fn sines<R: rand::Rng>(rng: &mut R, amp: f64, f_lo: f64, f_hi: f64, n: usize) -> Sines {
    Sines { terms: (0..n).map(|_| (amp / n as f64, rng.random_range(f_lo..f_hi), rng.random_range(0.0..TAU))).collect() }
}

impl ArmsAndTrunk {
    pub fn at(&self, t: f64) -> BodyState {
        let e = if self.envelope_s > 0.0 {
            min_jerk(t / self.envelope_s) * min_jerk((self.duration_s - t) / self.envelope_s)
        } else {
            1.0
        };
        let arm = |k: usize| mirror(std::array::from_fn(|j| e * self.joints[k][j].at(t)), k == 1);
        let turn = if self.turn_s > 0.0 { self.turn_rad * min_jerk(t / self.turn_s) } else { 0.0 };
        BodyState {
            trunk_heading_rad: self.heading_rad + turn + e * self.heading_sines.at(t),
            trunk_pitch_rad: e * self.pitch.at(t),
            trunk_roll_rad: e * self.roll.at(t),
            p_torso_earth_m: self.p0_m + e * Vector3::new(self.sway[0].at(t), self.sway[1].at(t), self.sway[2].at(t)),
            q_left_rad: arm(0),
            q_right_rad: arm(1),
        }
    }

    /// A scripted task: rest-to-rest moves through joint waypoints per arm (left, right; the
    /// arms' own θ1..θ7, not mirrored), the trunk still at `heading_rad`, `p0_m`.
    pub fn scripted(heading_rad: f64, p0_m: Vector3<f64>, arms: [[Waypoints; 7]; 2], duration_s: f64) -> Self {
        let [left, right] = arms;
        // `at` mirrors the right arm's θ1, θ2: store them mirrored so it gives them back.
        let right = right.into_iter().enumerate().map(|(j, mut w)| {
            if j < 2 {
                w.points.iter_mut().for_each(|p| p.1 = -p.1);
            }
            w
        });
        let right: Vec<Joint> = right.map(Joint::Waypoints).collect();
        let left: Vec<Joint> = left.into_iter().map(Joint::Waypoints).collect();
        let joints = [left.try_into().expect("7 joints"), right.try_into().expect("7 joints")];
        ArmsAndTrunk {
            joints,
            heading_rad,
            heading_sines: Sines::default(),
            turn_rad: 0.0,
            turn_s: 0.0,
            pitch: Sines::default(),
            roll: Sines::default(),
            sway: [Sines::default(), Sines::default(), Sines::default()],
            p0_m,
            envelope_s: 0.0,
            duration_s,
        }
    }

    /// A pose held by a person: the joints at `q_rad` (left, right: the arms' own θ1..θ7), the
    /// trunk upright at `heading_rad`, `p0_m`, all swaying slowly by about `sway_rad` (a person
    /// never stands perfectly still).
    pub fn held<R: rand::Rng>(rng: &mut R, q_rad: [[f64; 7]; 2], heading_rad: f64, p0_m: Vector3<f64>, sway_rad: f64) -> Self {
        let joints = std::array::from_fn(|k| {
            // `at` mirrors the right arm's θ1, θ2: store them mirrored so it gives them back.
            std::array::from_fn(|j| Joint::Sines(mirror(q_rad[k], k == 1)[j], sines(rng, sway_rad, 0.1, 0.4, 2)))
        });
        ArmsAndTrunk {
            joints,
            heading_rad,
            heading_sines: sines(rng, 0.5 * sway_rad, 0.05, 0.2, 1),
            turn_rad: 0.0,
            turn_s: 0.0,
            pitch: sines(rng, 0.5 * sway_rad, 0.1, 0.3, 1),
            roll: sines(rng, 0.5 * sway_rad, 0.1, 0.3, 1),
            sway: [sines(rng, 0.005, 0.1, 0.3, 1), sines(rng, 0.005, 0.1, 0.3, 1), Sines::default()],
            p0_m,
            envelope_s: 0.0,
            duration_s: f64::INFINITY,
        }
    }

    /// The same motion placed at `heading_rad` and `p0_m` (a task scripted before the operator
    /// knew where it would stand).
    pub fn placed(mut self, heading_rad: f64, p0_m: Vector3<f64>) -> Self {
        self.heading_rad = heading_rad;
        self.p0_m = p0_m;
        self
    }

    /// The trunk's heading this motion starts from [rad].
    pub fn heading_rad(&self) -> f64 {
        self.heading_rad
    }

    /// The warm-up: large turns of every segment about all axes (for the magnetometer
    /// calibration), the trunk turning round once and bending; starts and ends in the N-pose.
    pub fn warmup<R: rand::Rng>(rng: &mut R, heading_rad: f64, p0_m: Vector3<f64>, duration_s: f64) -> Self {
        // (centre, amplitude, frequency range [Hz]) per joint, in abduction for θ1.
        let spec = [
            (0.7, 0.7, (0.08, 0.12)),
            (0.0, 0.6, (0.10, 0.15)),
            (0.8, 1.0, (0.06, 0.09)),
            (0.8, 0.6, (0.12, 0.18)),
            (0.0, 1.0, (0.12, 0.17)),
            (0.0, 0.6, (0.15, 0.22)),
            (0.0, 0.3, (0.15, 0.22)),
        ];
        let joints = std::array::from_fn(|_| {
            std::array::from_fn(|j| {
                let (c, a, (lo, hi)) = spec[j];
                Joint::Sines(c, sines(rng, a, lo, hi, 1))
            })
        });
        ArmsAndTrunk {
            joints,
            heading_rad,
            heading_sines: sines(rng, 0.3, 0.05, 0.1, 1),
            turn_rad: TAU,
            turn_s: duration_s,
            pitch: Sines { terms: vec![(0.35, rng.random_range(0.08..0.12), 0.0), (0.1, 0.21, 1.0)] },
            roll: sines(rng, 0.25, 0.08, 0.14, 2),
            sway: [sines(rng, 0.05, 0.05, 0.2, 1), sines(rng, 0.05, 0.05, 0.2, 1), sines(rng, 0.02, 0.1, 0.3, 1)],
            p0_m,
            envelope_s: 1.5,
            duration_s,
        }
    }

    /// The task of a scenario, starting near the F-pose at heading ψ.
    pub fn task<R: rand::Rng>(rng: &mut R, scenario: Scenario, heading_rad: f64, p0_m: Vector3<f64>, duration_s: f64) -> Self {
        let joints: [[Joint; 7]; 2] = match scenario {
            Scenario::Reach => moves(rng, duration_s, (1.3, 2.2), (0.0, 0.0)),
            // Quick moves (0.35–0.6 s each, peaking near 300–500 °/s at the hand and above 2 g)
            // between holds, as when a subject swats or throws.
            Scenario::Fast => moves(rng, duration_s, (0.35, 0.6), (0.8, 1.5)),
            Scenario::Circle => std::array::from_fn(|_| {
                let f = rng.random_range(0.3..0.45);
                let r = rng.random_range(0.25..0.4);
                let circ = |c: f64, phase: f64| Joint::Sines(c, Sines { terms: vec![(r, f, phase)] });
                [
                    circ(0.35, FRAC_PI_2),
                    Joint::Sines(0.0, Sines { terms: vec![(0.1, f, 0.3)] }),
                    circ(1.1, 0.0),
                    Joint::Sines(0.5, Sines::default()),
                    Joint::Sines(0.3, Sines::default()),
                    Joint::Sines(0.0, Sines { terms: vec![(0.15, f, 1.0)] }),
                    Joint::Sines(0.0, Sines::default()),
                ]
            }),
            Scenario::Mixed => {
                let spec = [(0.35, 0.4), (0.0, 0.5), (0.9, 0.7), (0.9, 0.7), (0.0, 0.8), (0.0, 0.5), (0.0, 0.25)];
                std::array::from_fn(|_| std::array::from_fn(|j| Joint::Sines(spec[j].0, sines(rng, spec[j].1, 0.1, 0.3, 2))))
            }
        };
        let fast = scenario == Scenario::Fast;
        ArmsAndTrunk {
            joints,
            heading_rad,
            heading_sines: sines(rng, 0.5, 0.03, 0.06, 1),
            turn_rad: 0.0,
            turn_s: 0.0,
            pitch: sines(rng, 0.15, 0.05, 0.1, 2),
            roll: sines(rng, 0.08, 0.05, 0.1, 2),
            sway: [
                sines(rng, 0.04, 0.05, 0.15, 1),
                sines(rng, 0.04, 0.05, 0.15, 1),
                sines(rng, if fast { 0.03 } else { 0.01 }, 0.1, 0.3, 1),
            ],
            p0_m,
            envelope_s: 0.0,
            duration_s,
        }
    }
}
