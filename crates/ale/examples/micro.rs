fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(100000);
    let mut t = atari2600::tia::Tia::new(Default::default(), true);
    t.microbench_render(n);
    std::hint::black_box(&t);
}
