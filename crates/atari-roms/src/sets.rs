//! Named sets of games, as papers report them, so that benchmarks and sweeps can say
//! `atari57` instead of listing 57 ids.

/// The Atari-57 benchmark (Badia et al. 2020, "Agent57"; the 57 games of Mnih et al. 2015's
/// 49 plus 8 added since), as ALE ids.
pub const ATARI_57: &[&str] = &[
    "alien",
    "amidar",
    "assault",
    "asterix",
    "asteroids",
    "atlantis",
    "bank_heist",
    "battle_zone",
    "beam_rider",
    "berzerk",
    "bowling",
    "boxing",
    "breakout",
    "centipede",
    "chopper_command",
    "crazy_climber",
    "defender",
    "demon_attack",
    "double_dunk",
    "enduro",
    "fishing_derby",
    "freeway",
    "frostbite",
    "gopher",
    "gravitar",
    "hero",
    "ice_hockey",
    "jamesbond",
    "kangaroo",
    "krull",
    "kung_fu_master",
    "montezuma_revenge",
    "ms_pacman",
    "name_this_game",
    "phoenix",
    "pitfall",
    "pong",
    "private_eye",
    "qbert",
    "riverraid",
    "road_runner",
    "robotank",
    "seaquest",
    "skiing",
    "solaris",
    "space_invaders",
    "star_gunner",
    "surround",
    "tennis",
    "time_pilot",
    "tutankham",
    "up_n_down",
    "venture",
    "video_pinball",
    "wizard_of_wor",
    "yars_revenge",
    "zaxxon",
];

/// The seven games of Mnih et al. (2013), the first DQN paper.
pub const DQN_7: &[&str] =
    &["beam_rider", "breakout", "enduro", "pong", "qbert", "seaquest", "space_invaders"];

/// The 49 games of Mnih et al. (2015), "Human-level control through deep reinforcement
/// learning" (Nature): the Atari-57 set without the eight added since (Berzerk, Defender,
/// Phoenix, Pitfall!, Skiing, Solaris, Surround, Yars' Revenge).
pub const DQN_49: &[&str] = &[
    "alien",
    "amidar",
    "assault",
    "asterix",
    "asteroids",
    "atlantis",
    "bank_heist",
    "battle_zone",
    "beam_rider",
    "bowling",
    "boxing",
    "breakout",
    "centipede",
    "chopper_command",
    "crazy_climber",
    "demon_attack",
    "double_dunk",
    "enduro",
    "fishing_derby",
    "freeway",
    "frostbite",
    "gopher",
    "gravitar",
    "hero",
    "ice_hockey",
    "jamesbond",
    "kangaroo",
    "krull",
    "kung_fu_master",
    "montezuma_revenge",
    "ms_pacman",
    "name_this_game",
    "pong",
    "private_eye",
    "qbert",
    "riverraid",
    "road_runner",
    "robotank",
    "seaquest",
    "space_invaders",
    "star_gunner",
    "tennis",
    "time_pilot",
    "tutankham",
    "up_n_down",
    "venture",
    "video_pinball",
    "wizard_of_wor",
    "zaxxon",
];

/// The Atari 100k benchmark's 26 games (Kaiser et al. 2019, "Model-Based Reinforcement
/// Learning for Atari", the SimPLe paper; van Hasselt et al. 2019's Data-Efficient Rainbow
/// reports the same 26).
pub const ATARI_100K: &[&str] = &[
    "alien",
    "amidar",
    "assault",
    "asterix",
    "bank_heist",
    "battle_zone",
    "boxing",
    "breakout",
    "chopper_command",
    "crazy_climber",
    "demon_attack",
    "freeway",
    "frostbite",
    "gopher",
    "hero",
    "jamesbond",
    "kangaroo",
    "krull",
    "kung_fu_master",
    "ms_pacman",
    "pong",
    "private_eye",
    "qbert",
    "road_runner",
    "seaquest",
    "up_n_down",
];

/// The names [`named`] knows.
pub const SET_NAMES: &[&str] = &["all", "atari57", "dqn49", "atari100k", "dqn7"];

/// The games of a named set: `all` (every ROM ALE 0.12.1 has game settings for), `atari57`,
/// `dqn49`, `atari100k` or `dqn7`; `None` for another name.
pub fn named(name: &str) -> Option<Vec<&'static str>> {
    match name {
        "all" => Some(
            crate::SUPPORTED
                .iter()
                .map(|r| r.id)
                .filter(|id| !crate::sets::WITHOUT_SETTINGS.contains(id))
                .collect(),
        ),
        "atari57" => Some(ATARI_57.to_vec()),
        "dqn49" => Some(DQN_49.to_vec()),
        "atari100k" => Some(ATARI_100K.to_vec()),
        "dqn7" => Some(DQN_7.to_vec()),
        _ => None,
    }
}

/// ROMs that ale-py 0.12.1 ships but ALE has no game settings for (two-player games): Gymnasium
/// registers no environment for them.
pub const WITHOUT_SETTINGS: &[&str] = &["combat", "joust", "maze_craze", "warlords"];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sets_are_ale_games() {
        assert_eq!(ATARI_57.len(), 57);
        assert_eq!(DQN_49.len(), 49);
        assert_eq!(ATARI_100K.len(), 26);
        for g in DQN_49.iter().chain(ATARI_100K).chain(DQN_7) {
            assert!(ATARI_57.contains(g), "{g} is not in the Atari-57 set");
        }
        let added: Vec<_> = ATARI_57.iter().filter(|g| !DQN_49.contains(g)).collect();
        let since_2015 = [
            "berzerk",
            "defender",
            "phoenix",
            "pitfall",
            "skiing",
            "solaris",
            "surround",
            "yars_revenge",
        ];
        assert_eq!(added, since_2015.iter().collect::<Vec<_>>());
        assert_eq!(named("all").unwrap().len(), 104, "ALE 0.12.1 registers 104 games");
        for set in SET_NAMES {
            let games = named(set).unwrap();
            for g in &games {
                assert!(crate::find_by_id(g).is_some(), "{set}: {g} is not an ALE ROM");
                assert!(!WITHOUT_SETTINGS.contains(g), "{set}: {g} has no settings");
            }
            let mut sorted = games.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), games.len(), "{set} repeats a game");
        }
        assert_eq!(named("atari-57"), None);
    }
}
