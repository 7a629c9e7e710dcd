//! Which board is which: the suit's board ids (spec/protocol.md leaves them to the suit).
//! IMU boards carry ids 1..=7 in the order of [`Segment::ALL`] (1 torso, 2..4 left upper arm,
//! forearm, hand, 5..7 right); the pinch devices' haptic boards are 16 (left) and 17 (right).

use hapsuit_core::arm::{Segment, Side};

/// The first haptic board's id (the left hand's pinch device).
pub const HAPTIC_BOARD_BASE: u8 = 16;

/// The segment an IMU board id is mounted on.
pub fn imu_segment(board_id: u8) -> Option<Segment> {
    Segment::ALL.get(usize::from(board_id).checked_sub(1)?).copied()
}

/// The IMU board id of a segment.
pub fn imu_board(segment: Segment) -> u8 {
    segment.index() as u8 + 1
}

/// The side a haptic board id serves.
pub fn haptic_side(board_id: u8) -> Option<Side> {
    match board_id.checked_sub(HAPTIC_BOARD_BASE)? {
        0 => Some(Side::Left),
        1 => Some(Side::Right),
        _ => None,
    }
}

/// The haptic board id of a side.
pub fn haptic_board(side: Side) -> u8 {
    HAPTIC_BOARD_BASE + if side == Side::Left { 0 } else { 1 }
}

/// What a board of the suit is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoardRole {
    Imu(Segment),
    Haptic(Side),
}

impl BoardRole {
    /// The board's name: its segment's (`left_forearm`), or `left_pinch` / `right_pinch`.
    pub fn name(self) -> String {
        match self {
            BoardRole::Imu(s) => s.name(),
            BoardRole::Haptic(side) => format!("{}_pinch", side.name()),
        }
    }

    /// `imu` or `haptic`.
    pub fn kind(self) -> &'static str {
        match self {
            BoardRole::Imu(_) => "imu",
            BoardRole::Haptic(_) => "haptic",
        }
    }
}

/// What board `board_id` is, if the suit has it.
pub fn board_role(board_id: u8) -> Option<BoardRole> {
    imu_segment(board_id).map(BoardRole::Imu).or_else(|| haptic_side(board_id).map(BoardRole::Haptic))
}

/// Every board of the suit: the IMU boards in the order of [`Segment::ALL`], then the haptic ones.
pub fn suit_boards() -> impl Iterator<Item = (u8, BoardRole)> {
    let imu = Segment::ALL.into_iter().map(|s| (imu_board(s), BoardRole::Imu(s)));
    imu.chain(Side::BOTH.into_iter().map(|s| (haptic_board(s), BoardRole::Haptic(s))))
}

/// A side's index in the pipeline's per-side arrays (left 0, right 1, as [`Side::BOTH`]).
pub fn side_index(side: Side) -> usize {
    if side == Side::Left { 0 } else { 1 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip() {
        for seg in Segment::ALL {
            assert_eq!(imu_segment(imu_board(seg)), Some(seg));
        }
        assert_eq!(imu_segment(0), None);
        assert_eq!(imu_segment(8), None);
        for side in Side::BOTH {
            assert_eq!(haptic_side(haptic_board(side)), Some(side));
        }
        assert_eq!(haptic_side(18), None);
        assert_eq!(haptic_side(3), None);
    }

    #[test]
    fn the_suit_lists_nine_boards_each_found_by_its_id() {
        let boards: Vec<_> = suit_boards().collect();
        assert_eq!(boards.iter().map(|b| b.0).collect::<Vec<_>>(), [1, 2, 3, 4, 5, 6, 7, 16, 17]);
        for (id, role) in &boards {
            assert_eq!(board_role(*id), Some(*role));
        }
        assert_eq!(boards[2].1.name(), "left_forearm");
        assert_eq!(boards[8].1.name(), "right_pinch");
        assert_eq!((boards[0].1.kind(), boards[7].1.kind()), ("imu", "haptic"));
        assert_eq!(board_role(9), None);
    }
}
