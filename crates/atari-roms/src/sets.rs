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

/// The names [`named`] knows.
pub const SET_NAMES: &[&str] = &["all", "atari57", "dqn7"];

/// The games of a named set: `all` (every ROM ALE 0.12.1 has game settings for), `atari57`
/// or `dqn7`; `None` for another name.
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
