//! Emulates a fixed number of frames of random play, for counting instructions per frame under
//! callgrind (wall-clock speed is `atari-dqn bench emulator`'s job):
//! `cargo run --release -p ale --example frames -- [game] [frames] [undrawn]`, defaults
//! `breakout 2000`; any third argument turns drawing off.

use std::error::Error;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let id = args.next().unwrap_or_else(|| "breakout".into());
    let frames: u64 = match args.next() {
        Some(n) => n.parse().map_err(|e| format!("frames must be a count, got {n:?}: {e}"))?,
        None => 2000,
    };
    let draw = args.next().is_none();
    let rom = atari_roms::RomDir::default_location()
        .load_or_install(&id, |notice| eprintln!("note: {notice}"))?;
    let settings = ale::AleSettings { repeat_action_probability: 0.0, ..Default::default() };
    let mut ale = ale::Ale::new(&rom.bytes, &rom.md5, settings)?;
    ale.set_drawing(draw);
    let mut rng = ale::bench::XorShift::new(0);
    for _ in 0..frames {
        ale.act(ale::ALL_ACTIONS[rng.below(18) as usize], 1.0);
        if ale.is_terminal() {
            ale.reset_game()?;
        }
    }
    Ok(())
}
