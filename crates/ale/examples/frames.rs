//! Runs a fixed number of frames (for instruction counting under callgrind).
fn main() {
    let id = std::env::args().nth(1).unwrap_or("breakout".into());
    let n: u64 = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let path = format!("{}/.local/share/atari-dqn/roms/{id}.bin", std::env::var("HOME").unwrap());
    let rom = std::fs::read(path).unwrap();
    let md5 = format!("{:x}", md5::compute(&rom));
    let mut ale = ale::Ale::new(
        &rom,
        &md5,
        ale::AleSettings { repeat_action_probability: 0.0, ..Default::default() },
    )
    .unwrap();
    ale.set_drawing(std::env::args().nth(3).is_none());
    let mut rng = ale::bench::XorShift::new(0);
    for _ in 0..n {
        ale.act(ale::ALL_ACTIONS[rng.below(18) as usize], 1.0);
        if ale.is_terminal() {
            ale.reset_game().unwrap();
        }
    }
}
