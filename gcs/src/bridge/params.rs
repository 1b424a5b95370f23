//! The vehicle's parameters in the MAVLink world (SPEC §10): the 18 PID gains, by
//! index and by name, REAL32, as the vehicle last reported them.

use hexa_protocol::{GainTerm, LoopAxis, TokenId};
use mavlink::dialects::common::{MavMessage, MavParamType, PARAM_VALUE_DATA};

use crate::station::Station;

/// Every parameter, in index order: the 18 PID gains of the dictionary, named as
/// ArduPilot-style ground stations expect (`ATT_ROLL_P`, `POS_Z_D`).
pub const PARAMS: [(&str, LoopAxis, GainTerm); 18] = {
    use GainTerm::{D, I, P};
    use LoopAxis::{Pitch, Roll, X, Y, Yaw, Z};
    [
        ("ATT_ROLL_P", Roll, P),
        ("ATT_ROLL_I", Roll, I),
        ("ATT_ROLL_D", Roll, D),
        ("ATT_PITCH_P", Pitch, P),
        ("ATT_PITCH_I", Pitch, I),
        ("ATT_PITCH_D", Pitch, D),
        ("ATT_YAW_P", Yaw, P),
        ("ATT_YAW_I", Yaw, I),
        ("ATT_YAW_D", Yaw, D),
        ("POS_X_P", X, P),
        ("POS_X_I", X, I),
        ("POS_X_D", X, D),
        ("POS_Y_P", Y, P),
        ("POS_Y_I", Y, I),
        ("POS_Y_D", Y, D),
        ("POS_Z_P", Z, P),
        ("POS_Z_I", Z, I),
        ("POS_Z_D", Z, D),
    ]
};

/// The editor slot of a term in [`Tuning::edit`].
pub const fn term_slot(t: GainTerm) -> usize {
    match t {
        GainTerm::P => 0,
        GainTerm::I => 1,
        GainTerm::D => 2,
    }
}

pub fn param_index(name: &str) -> Option<usize> {
    PARAMS.iter().position(|(n, _, _)| *n == name)
}

/// PARAM_VALUE of parameter `index` as the vehicle reports it (`None` before it has).
pub fn param_value(station: &Station, index: usize) -> Option<MavMessage> {
    let (name, axis, term) = PARAMS.get(index)?;
    let v = station.store.latest_physical(TokenId::gain(*term, *axis))?;
    Some(MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
        param_value: v as f32,
        param_count: PARAMS.len() as u16,
        param_index: index as u16,
        param_id: (*name).into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_gain_of_the_dictionary_is_one_parameter() {
        let mut ids: Vec<TokenId> = PARAMS
            .iter()
            .map(|(_, a, t)| TokenId::gain(*t, *a))
            .collect();
        ids.sort_by_key(|id| *id as usize);
        ids.dedup();
        let gains = TokenId::ALL
            .iter()
            .filter(|id| id.entry().group == hexa_protocol::Group::Gains)
            .count();
        assert_eq!((ids.len(), gains), (18, 18));
        for (name, _, t) in PARAMS {
            assert!(name.ends_with(match t {
                GainTerm::P => "_P",
                GainTerm::I => "_I",
                GainTerm::D => "_D",
            }));
            assert!(name.len() <= 16, "PARAM_VALUE carries 16 characters");
        }
    }
}
