//! Frames per second of random play (a development aid; `atari-dqn bench emulator` is the
//! benchmark).
fn main() {
    let id = std::env::args().nth(1).unwrap_or("breakout".into());
    let path = format!("{}/.local/share/atari-dqn/roms/{id}.bin", std::env::var("HOME").unwrap());
    let rom = std::fs::read(path).unwrap();
    let md5 = format!("{:x}", md5::compute(&rom));
    for draw in [true, false] {
        let t = ale::bench::random_play(&rom, &md5, std::time::Duration::from_secs(5), 0, draw)
            .unwrap();
        println!("{id} (draw {draw}): {:.0} frames/s", t.per_second());
    }
}
