//! The 6532 RIOT: 128 bytes of RAM, the interval timer, and the two I/O ports (joystick
//! directions and paddle buttons on port A, console switches on port B).
//!
//! The timer is Stella 2.x's: it is not ticked, its value is computed from the cycle count at
//! which it was written, including the quirky "read after interrupt" behaviour that decides what
//! value it shows once it has wrapped.

use crate::input::Input;
use crate::random::Mt19937;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Riot {
    pub ram: [u8; 128],
    timer: u32,
    interval_shift: u32,
    cycles_when_timer_set: u32,
    cycles_when_interrupt_reset: u32,
    timer_read_after_interrupt: bool,
    ddra: u8,
    ddrb: u8,
}

impl Riot {
    /// Power-on: RAM filled from the system RNG (128 draws), then a reset (one more draw).
    pub fn power_on(rng: &mut Mt19937) -> Self {
        let mut ram = [0u8; 128];
        for b in ram.iter_mut() {
            *b = rng.next_u32() as u8;
        }
        let mut riot = Riot {
            ram,
            timer: 0,
            interval_shift: 6,
            cycles_when_timer_set: 0,
            cycles_when_interrupt_reset: 0,
            timer_read_after_interrupt: false,
            ddra: 0,
            ddrb: 0,
        };
        riot.reset(rng);
        riot
    }

    /// Console reset: a random timer value in 25..100 with a 64-cycle interval; RAM is kept.
    pub fn reset(&mut self, rng: &mut Mt19937) {
        self.timer = 25 + (rng.next_u32() % 75);
        self.interval_shift = 6;
        self.cycles_when_timer_set = 0;
        self.cycles_when_interrupt_reset = 0;
        self.timer_read_after_interrupt = false;
        self.ddra = 0;
        self.ddrb = 0;
    }

    /// The system clock is about to be rewound by `cycles` (start of a frame).
    pub fn system_cycles_reset(&mut self, cycles: u32) {
        self.cycles_when_timer_set = self.cycles_when_timer_set.wrapping_sub(cycles);
        self.cycles_when_interrupt_reset = self.cycles_when_interrupt_reset.wrapping_sub(cycles);
    }

    /// A read of a RIOT register (not RAM). `cycles` is the system clock.
    pub fn peek(&mut self, addr: u16, cycles: u32, input: &mut Input) -> u8 {
        match addr & 0x07 {
            0x00 => input.swcha(),
            0x01 => self.ddra,
            0x02 => input.swchb(),
            0x03 => self.ddrb,
            0x04 | 0x06 => self.read_timer(cycles),
            _ => {
                let delta = cycles.wrapping_sub(1).wrapping_sub(self.cycles_when_timer_set);
                let timer = self.timer as i32 - (delta >> self.interval_shift) as i32 - 1;
                if timer >= 0 || self.timer_read_after_interrupt {
                    0x00
                } else {
                    0x80
                }
            }
        }
    }

    /// How many reads at `first`, `first + period`, ... (at most `max` of them) of the timer
    /// (`register` 4 or 6, INTIM) or of the interrupt flag (5 or 7, TIMINT) would all return a
    /// value in `accept` without side effect, and the value of the last of those. That is what
    /// lets the CPU skip a loop polling the register exactly. `None` when this cannot be told
    /// (the timer reads of intervals under 8 cycles, which can jump over a value between two
    /// reads, or a clock too far from the timer's write).
    ///
    /// Before it expires the timer reads `timer - (d >> shift) - 1` (`d` cycles after its
    /// write, less one), a value that only falls, and reading it has no side effect; after, a
    /// read latches the interrupt, so no read at or past the expiry is counted. The flag reads
    /// 0 until the timer expires (always, once a timer read has latched the interrupt) and 0x80
    /// after, and reading it never has a side effect.
    pub fn steady_reads(
        &self,
        first: u32,
        period: u32,
        max: u32,
        register: u16,
        accept: std::ops::RangeInclusive<u8>,
    ) -> Option<(u32, u8)> {
        if period == 0 {
            return None;
        }
        let d0 = first.wrapping_sub(1).wrapping_sub(self.cycles_when_timer_set);
        if d0 >= 1 << 30 {
            return None;
        }
        let (d0, period, shift, timer) =
            (d0 as i64, period as i64, self.interval_shift, self.timer as i64);
        // Reads at d0, d0 + period, ... up to d0 + (n - 1) * period are counted.
        let count_until = |last_d: i64| -> u32 {
            if last_d < d0 {
                0
            } else {
                ((last_d - d0) / period + 1).min(max as i64) as u32
            }
        };
        let (n, last) = match register & 0x07 {
            0x04 | 0x06 => {
                if shift < 3 {
                    return None;
                }
                let value = |d: i64| timer - (d >> shift) - 1;
                let (lo, hi) = (*accept.start() as i64, *accept.end() as i64);
                // Not expired (value >= 0) and in range; the value only falls, so the reads
                // that count are a prefix, once the first is at most `hi`.
                if value(d0) > hi || value(d0) < lo.max(0) {
                    return Some((0, 0));
                }
                // value(d) >= lo  <=>  d >> shift <= timer - 1 - lo  <=>  d < (timer - lo) << shift
                let n = count_until(((timer - lo.max(0)) << shift) - 1);
                (n, value(d0 + (n as i64 - 1).max(0) * period) as u8)
            }
            _ => {
                let zero_until =
                    if self.timer_read_after_interrupt { i64::MAX } else { (timer << shift) - 1 };
                if accept.contains(&0) && d0 <= zero_until {
                    (count_until(zero_until), 0)
                } else if accept.contains(&0x80) && d0 > zero_until {
                    (max, 0x80)
                } else {
                    return Some((0, 0));
                }
            }
        };
        Some(if n == 0 { (0, 0) } else { (n, last) })
    }

    fn read_timer(&mut self, cycles: u32) -> u8 {
        let delta = cycles.wrapping_sub(1).wrapping_sub(self.cycles_when_timer_set);
        let timer = self.timer as i32 - (delta >> self.interval_shift) as i32 - 1;
        if timer >= 0 {
            return timer as u8;
        }
        let after = (self.timer << self.interval_shift) as i32 - delta as i32 - 1;
        if after <= -2 && !self.timer_read_after_interrupt {
            self.timer_read_after_interrupt = true;
            self.cycles_when_interrupt_reset = cycles;
        }
        if self.timer_read_after_interrupt {
            let offset = self.cycles_when_interrupt_reset.wrapping_sub(
                self.cycles_when_timer_set.wrapping_add(self.timer << self.interval_shift),
            ) as i32;
            let t = self.timer as i32 - (delta >> self.interval_shift) as i32 - offset;
            t as u8
        } else {
            after as u8
        }
    }

    /// A write to a RIOT register (not RAM).
    pub fn poke(&mut self, addr: u16, value: u8, cycles: u32) {
        match addr & 0x07 {
            0x00 | 0x02 | 0x03 => {} // controllers and switches ignore port writes here
            0x01 => self.ddra = value,
            _ => {
                let shift = match addr & 0x17 {
                    0x14 => 0,
                    0x15 => 3,
                    0x16 => 6,
                    0x17 => 10,
                    _ => return, // edge-detect control: no effect in Stella
                };
                self.timer = value as u32;
                self.interval_shift = shift;
                self.cycles_when_timer_set = cycles;
                self.timer_read_after_interrupt = false;
            }
        }
    }
}

crate::persist_fields!(Riot {
    ram,
    timer,
    interval_shift,
    cycles_when_timer_set,
    cycles_when_interrupt_reset,
    timer_read_after_interrupt,
    ddra,
    ddrb,
});

#[cfg(test)]
mod tests {
    use super::*;

    fn riot() -> Riot {
        Riot::power_on(&mut Mt19937::new(4_753_849))
    }

    #[test]
    fn timer_counts_down_in_intervals() {
        let mut r = riot();
        let mut input = Input::default();
        // TIM64T = 10 written at cycle 100.
        r.poke(0x296, 10, 100);
        // One cycle later the timer reads 10 - 0 - 1 = 9 (Stella subtracts one).
        assert_eq!(r.peek(0x284, 101, &mut input), 9);
        assert_eq!(r.peek(0x284, 101 + 64, &mut input), 8);
        assert_eq!(r.peek(0x285, 101 + 64, &mut input), 0x00);
    }

    #[test]
    fn timer_wraps_and_sets_interrupt_flag() {
        let mut r = riot();
        let mut input = Input::default();
        r.poke(0x294, 2, 0); // TIM1T = 2
        assert_eq!(r.peek(0x285, 2, &mut input), 0x00);
        assert_eq!(r.peek(0x285, 3, &mut input), 0x80);
        assert_eq!(r.peek(0x285, 10, &mut input), 0x80);
        // Reading the timer after it expired latches the interrupt and stops reporting it.
        let _ = r.peek(0x284, 10, &mut input);
        assert_eq!(r.peek(0x285, 11, &mut input), 0x00);
    }

    #[test]
    fn steady_reads_agree_with_reading() {
        let mut input = Input::default();
        for (shift_addr, value) in [(0x295u16, 5u8), (0x296, 40), (0x297, 3), (0x296, 2)] {
            for start in [0u32, 3, 17] {
                for period in [7u32, 8] {
                    let mut r = riot();
                    r.poke(shift_addr, value, start);
                    let first = start + 4;
                    let (n, last) =
                        r.steady_reads(first, period, u32::MAX, 0x284, 2..=255).unwrap();
                    let mut seen = 0;
                    let mut got_last = 0;
                    loop {
                        let v = r.clone().peek(0x284, first + seen * period, &mut input);
                        if v < 2 {
                            break;
                        }
                        got_last = v;
                        seen += 1;
                    }
                    assert_eq!(
                        (n, if n > 0 { last } else { 0 }),
                        (seen, got_last),
                        "{shift_addr:x} {value} {start} {period}"
                    );
                }
            }
        }
        // TIM1T counts too fast to skip safely.
        let mut r = riot();
        r.poke(0x294, 100, 0);
        assert_eq!(r.steady_reads(4, 7, u32::MAX, 0x284, 2..=255), None);
    }

    #[test]
    fn ram_comes_from_the_system_rng() {
        let mut rng = Mt19937::new(4_753_849);
        let first = rng.next_u32() as u8;
        assert_eq!(riot().ram[0], first);
    }
}
