//! The arena: walls, the two sides, the three lights and the painted floor (MODEL 1).

use crate::config::ArenaConfig;
use crate::error::Error;
use crate::geometry::Vec2;

/// Floor colour of a painted zone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colour {
    Grey,
    Black,
}

impl Colour {
    /// What the floor sensor reads over this colour (white reads 0).
    pub fn reading(self) -> f64 {
        match self {
            Colour::Grey => 0.5,
            Colour::Black => 1.0,
        }
    }
}

/// Which way the door may turn, seen from above with +y up and +x right.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rotation {
    Clockwise,
    Anticlockwise,
}

impl Rotation {
    /// Sign of the door angle's change (angles are anticlockwise positive).
    pub fn sign(self) -> f64 {
        match self {
            Rotation::Clockwise => -1.0,
            Rotation::Anticlockwise => 1.0,
        }
    }
}

/// One of the four floor combinations; the first digit is the zone near L1, the second near L2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Environment {
    E10,
    E01,
    E00,
    E11,
}

impl Environment {
    pub const ALL: [Environment; 4] = [
        Environment::E10,
        Environment::E01,
        Environment::E00,
        Environment::E11,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Environment::E10 => "E10",
            Environment::E01 => "E01",
            Environment::E00 => "E00",
            Environment::E11 => "E11",
        }
    }

    pub fn parse(name: &str) -> Result<Environment, Error> {
        Environment::ALL
            .into_iter()
            .find(|e| e.name() == name)
            .ok_or_else(|| {
                Error::invalid(
                    "environment",
                    format!("{name:?}"),
                    "one of \"E10\", \"E01\", \"E00\", \"E11\"",
                )
            })
    }

    /// Colour of the zone on a side: near L1 for the lower side, near L2 for the upper.
    pub fn colour(self, side: Side) -> Colour {
        let (lower, upper) = match self {
            Environment::E10 => (Colour::Black, Colour::Grey),
            Environment::E01 => (Colour::Grey, Colour::Black),
            Environment::E00 => (Colour::Grey, Colour::Grey),
            Environment::E11 => (Colour::Black, Colour::Black),
        };
        match side {
            Side::Lower => lower,
            Side::Upper => upper,
        }
    }

    /// Different colours open the door anticlockwise, equal colours clockwise (MODEL 2.2).
    pub fn rotation(self) -> Rotation {
        match self {
            Environment::E10 | Environment::E01 => Rotation::Anticlockwise,
            Environment::E00 | Environment::E11 => Rotation::Clockwise,
        }
    }
}

/// The half of the arena below the door (y < 0) or above it; as an index (`side as usize`),
/// the lower is 0, as [`crate::task::Intervention`] counts the sides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    Lower = 0,
    Upper = 1,
}

impl Side {
    pub fn of(p: Vec2) -> Side {
        if p.y < 0.0 {
            Side::Lower
        } else {
            Side::Upper
        }
    }
}

/// The two phases of a trial; they set which lights are on (MODEL 1.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    One,
    Two,
}

impl Phase {
    pub fn number(self) -> u8 {
        match self {
            Phase::One => 1,
            Phase::Two => 2,
        }
    }

    /// (L1, L2, L3) lit.
    pub fn lights(self) -> [bool; 3] {
        match self {
            Phase::One => [true, true, false],
            Phase::Two => [false, false, true],
        }
    }
}

/// Fixed geometry of the arena, derived once from its config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arena {
    pub half_width: f64,
    pub half_length: f64,
    pub zone_radius: f64,
    /// L1, L2, L3.
    pub lights: [Vec2; 3],
}

impl Arena {
    pub fn new(c: &ArenaConfig) -> Self {
        Self {
            half_width: c.width / 2.0,
            half_length: c.length / 2.0,
            zone_radius: c.zone_radius,
            lights: [
                Vec2::new(0.0, -c.side_light_y),
                Vec2::new(0.0, c.side_light_y),
                Vec2::ZERO,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn environments_colour_their_zones_and_pick_the_rotation() {
        assert_eq!(Environment::E10.colour(Side::Lower), Colour::Black);
        assert_eq!(Environment::E10.colour(Side::Upper), Colour::Grey);
        assert_eq!(Environment::E01.colour(Side::Upper), Colour::Black);
        assert_eq!(Environment::E10.rotation(), Rotation::Anticlockwise);
        assert_eq!(Environment::E01.rotation(), Rotation::Anticlockwise);
        assert_eq!(Environment::E00.rotation(), Rotation::Clockwise);
        assert_eq!(Environment::E11.rotation(), Rotation::Clockwise);
        assert!(Environment::parse("E12")
            .unwrap_err()
            .to_string()
            .contains("E12"));
    }

    #[test]
    fn each_phase_lights_its_lamps() {
        assert_eq!(Phase::One.lights(), [true, true, false]);
        assert_eq!(Phase::Two.lights(), [false, false, true]);
        assert_eq!(Phase::Two.number(), 2);
    }
}
