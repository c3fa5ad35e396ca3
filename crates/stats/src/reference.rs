//! The random and human reference scores of the Atari-57 games, which human-normalised scores
//! are measured against: `(score - random) / (human - random)`, so 0 is a uniformly random
//! policy and 1 a professional human tester.
//!
//! The numbers are those of Badia et al. (2020), "Agent57: Outperforming the Atari Human
//! Benchmark", Appendix H (the random and human columns of its per-game score tables), in
//! the form DeepMind's DQN Zoo publishes them (Quan and Ostrovski 2020, "DQN Zoo: Reference
//! implementations of DQN-based agents", `dqn_zoo/atari_data.py`), which the data of
//! rliable's Atari-200M scores (Agarwal et al. 2021) and Dopamine's baselines are normalised
//! with. The 49 games of Mnih et al. (2015) keep that paper's human scores; the random scores
//! are those of the no-op-start evaluation. Checked entry by entry against three independent
//! copies of the table (DQN Zoo's, Reincarnating RL's `atari_scores.py`, and a copy credited
//! to rliable/MuZero); the only disagreement is Video Pinball's random score, 16,256.9 here
//! (Agent57, DQN Zoo) and 0.0 in Reincarnating RL, whose random agent was evaluated
//! differently (DQN Zoo notes that the random score can exceed the human one there).

/// A game's reference scores.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// The ALE id (`ms_pacman`).
    pub game: &'static str,
    /// Mean score of a uniformly random policy.
    pub random: f64,
    /// Mean score of the human testers.
    pub human: f64,
}

impl Reference {
    /// `(score - random) / (human - random)`.
    pub fn normalise(&self, score: f64) -> f64 {
        (score - self.random) / (self.human - self.random)
    }
}

macro_rules! table {
    ($($game:literal: $random:literal, $human:literal;)*) => {
        /// The 57 games' reference scores, in ALE id order.
        pub const REFERENCES: &[Reference] =
            &[$(Reference { game: $game, random: $random, human: $human }),*];
    };
}

table! {
    "alien": 227.8, 7127.7;
    "amidar": 5.8, 1719.5;
    "assault": 222.4, 742.0;
    "asterix": 210.0, 8503.3;
    "asteroids": 719.1, 47388.7;
    "atlantis": 12850.0, 29028.1;
    "bank_heist": 14.2, 753.1;
    "battle_zone": 2360.0, 37187.5;
    "beam_rider": 363.9, 16926.5;
    "berzerk": 123.7, 2630.4;
    "bowling": 23.1, 160.7;
    "boxing": 0.1, 12.1;
    "breakout": 1.7, 30.5;
    "centipede": 2090.9, 12017.0;
    "chopper_command": 811.0, 7387.8;
    "crazy_climber": 10780.5, 35829.4;
    "defender": 2874.5, 18688.9;
    "demon_attack": 152.1, 1971.0;
    "double_dunk": -18.6, -16.4;
    "enduro": 0.0, 860.5;
    "fishing_derby": -91.7, -38.7;
    "freeway": 0.0, 29.6;
    "frostbite": 65.2, 4334.7;
    "gopher": 257.6, 2412.5;
    "gravitar": 173.0, 3351.4;
    "hero": 1027.0, 30826.4;
    "ice_hockey": -11.2, 0.9;
    "jamesbond": 29.0, 302.8;
    "kangaroo": 52.0, 3035.0;
    "krull": 1598.0, 2665.5;
    "kung_fu_master": 258.5, 22736.3;
    "montezuma_revenge": 0.0, 4753.3;
    "ms_pacman": 307.3, 6951.6;
    "name_this_game": 2292.3, 8049.0;
    "phoenix": 761.4, 7242.6;
    "pitfall": -229.4, 6463.7;
    "pong": -20.7, 14.6;
    "private_eye": 24.9, 69571.3;
    "qbert": 163.9, 13455.0;
    "riverraid": 1338.5, 17118.0;
    "road_runner": 11.5, 7845.0;
    "robotank": 2.2, 11.9;
    "seaquest": 68.4, 42054.7;
    "skiing": -17098.1, -4336.9;
    "solaris": 1236.3, 12326.7;
    "space_invaders": 148.0, 1668.7;
    "star_gunner": 664.0, 10250.0;
    "surround": -10.0, 6.5;
    "tennis": -23.8, -8.3;
    "time_pilot": 3568.0, 5229.2;
    "tutankham": 11.4, 167.6;
    "up_n_down": 533.4, 11693.2;
    "venture": 0.0, 1187.5;
    "video_pinball": 16256.9, 17667.9;
    "wizard_of_wor": 563.5, 4756.5;
    "yars_revenge": 3092.9, 54576.9;
    "zaxxon": 32.5, 9173.3;
}

/// The reference scores of an ALE id; `None` for a game outside the 57.
pub fn reference(game: &str) -> Option<&'static Reference> {
    REFERENCES.iter().find(|r| r.game == game)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_the_57_games_once_each_and_humans_beat_random() {
        assert_eq!(REFERENCES.len(), 57);
        let mut ids: Vec<&str> = REFERENCES.iter().map(|r| r.game).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), 57);
        for r in REFERENCES {
            assert!(r.human > r.random, "{}: human {} <= random {}", r.game, r.human, r.random);
        }
    }

    #[test]
    fn normalisation_puts_random_at_0_and_human_at_1() {
        let pong = reference("pong").unwrap();
        assert_eq!(pong.normalise(-20.7), 0.0);
        assert_eq!(pong.normalise(14.6), 1.0);
        let breakout = reference("breakout").unwrap();
        assert!((breakout.normalise(401.2) - 13.871527777777777).abs() < 1e-12);
        assert!(reference("adventure").is_none());
    }

    #[test]
    fn the_games_are_the_atari_57_set() {
        let ids: Vec<&str> = REFERENCES.iter().map(|r| r.game).collect();
        assert_eq!(ids, atari_roms::sets::ATARI_57);
    }
}
