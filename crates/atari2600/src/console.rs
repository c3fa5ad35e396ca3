//! The whole console: CPU plus bus, powered on and reset the way ALE's Stella does it.

use crate::bus::{AddressLine13, SystemBus};
use crate::cart::{CartError, CartKind, Cartridge};
use crate::cpu::Cpu;
use crate::input::Input;
use crate::properties::{Format, Properties};
use crate::random::Mt19937;
use crate::riot::Riot;
use crate::state::{Persist, StateError};
use crate::tia::{Geometry, Tia};

/// ALE's `system_random_seed`: the seed of the RNG that fills RAM and the timer at power-on.
pub const SYSTEM_RANDOM_SEED: u32 = 4_753_849;

/// Instructions the CPU may run per frame before Stella gives up on the frame (and greys it).
const INSTRUCTIONS_PER_UPDATE: u32 = 25_000;

/// An Atari 2600 with a cartridge inserted. `Clone` is a complete save state.
#[derive(Debug, Clone)]
pub struct Console {
    pub cpu: Cpu,
    pub bus: SystemBus,
    properties: Properties,
    pal: bool,
    /// The ROM's MD5, which a saved state must match.
    md5: String,
}

impl Console {
    /// Inserts a ROM and powers on, exactly as Stella's `Console` constructor does for ALE:
    /// RAM and timer from the fixed-seed system RNG, then (when the TV standard is not in the
    /// properties) a reset and 60 frames to count scanlines, then the power-on reset.
    pub fn new(rom: &[u8], md5: &str) -> Result<Console, CartError> {
        let properties = Properties::for_md5(md5);
        Console::with_properties(rom, md5, properties)
    }

    pub fn with_properties(
        rom: &[u8],
        md5: &str,
        properties: Properties,
    ) -> Result<Console, CartError> {
        let cart = Cartridge::new(rom, md5)?;
        let mut rng = Mt19937::new(SYSTEM_RANDOM_SEED);
        let riot = Riot::power_on(&mut rng);
        let geometry = Geometry { ystart: properties.ystart, height: properties.height };
        let tia = Tia::new(geometry, properties.hmove_blanks);
        let mut input = Input::new(
            [properties.left, properties.right],
            properties.left_difficulty_a,
            properties.right_difficulty_a,
            properties.color_tv,
        );
        if properties.swap_ports {
            input.ports = [properties.right, properties.left];
            input.jacks = [1, 0];
        }
        let bus = SystemBus::new(riot, tia, cart, input, rng);
        let mut console =
            Console { cpu: Cpu::default(), bus, properties, pal: false, md5: md5.to_string() };

        let format = match console.properties.format {
            Format::AutoDetect => {
                console.system_reset();
                let mut pal_count = 0;
                for i in 0..60 {
                    console.run_frame();
                    if i >= 30 && console.bus.tia.scanlines(console.bus.cycles) > 285 {
                        pal_count += 1;
                    }
                }
                if pal_count >= 15 {
                    Format::Pal
                } else {
                    Format::Ntsc
                }
            }
            f => f,
        };
        console.pal = format == Format::Pal;
        if console.pal && console.properties.height == 210 {
            console.properties.height = 250;
            let g = Geometry { ystart: console.properties.ystart, height: 250 };
            // Stella edits the property; the TIA reads it again at the reset below.
            console.bus.tia.set_geometry(g);
        }
        console.system_reset();
        Ok(console)
    }

    /// The complete machine state (everything but the ROM) as bytes.
    pub fn save_state(&self) -> Vec<u8> {
        let mut out = Vec::new();
        self.md5.save(&mut out);
        self.cpu.save(&mut out);
        self.bus.save(&mut out);
        self.pal.save(&mut out);
        out
    }

    /// Restores a state written by [`Console::save_state`] for the same ROM. On error the
    /// console may be partly overwritten; load into a fresh one if that matters.
    pub fn load_state(&mut self, mut bytes: &[u8]) -> Result<(), StateError> {
        let mut md5 = String::new();
        md5.load(&mut bytes)?;
        if md5 != self.md5 {
            return Err(StateError::WrongRom { found: md5, expected: self.md5.clone() });
        }
        self.cpu.load(&mut bytes)?;
        self.bus.load(&mut bytes)?;
        self.pal.load(&mut bytes)?;
        if !bytes.is_empty() {
            return Err(StateError::TrailingBytes(bytes.len()));
        }
        Ok(())
    }

    pub fn properties(&self) -> &Properties {
        &self.properties
    }

    pub fn is_pal(&self) -> bool {
        self.pal
    }

    pub fn cart_kind(&self) -> CartKind {
        self.bus.cart.kind()
    }

    /// `System::reset`: rewind the clock, reset RIOT, TIA and cartridge (in that order, as they
    /// were attached), then the CPU. RAM keeps its contents.
    pub fn system_reset(&mut self) {
        self.bus.reset_cycles();
        let SystemBus { riot, tia, cart, rng, cycles, .. } = &mut self.bus;
        riot.reset(rng);
        tia.reset(*cycles, self.pal);
        cart.reset(rng, *cycles);
        self.cpu.reset(&mut self.bus);
    }

    /// Emulates until the TIA finishes a frame (`TIA::update`). A frame that does not finish
    /// within Stella's instruction budget is greyed out and continued on the next call.
    pub fn run_frame(&mut self) {
        if self.bus.tia.needs_new_frame() {
            let clocks = self.bus.tia.clocks_into_line(self.bus.cycles);
            self.bus.reset_cycles();
            self.bus.tia.start_frame(clocks);
        }
        self.bus.tia.begin_update();
        match AddressLine13::new(&mut self.bus) {
            Some(mut fe) => self.cpu.execute(&mut fe, INSTRUCTIONS_PER_UPDATE),
            None => self.cpu.execute(&mut self.bus, INSTRUCTIONS_PER_UPDATE),
        };
        self.bus.tia.finish_update(self.bus.cycles);
    }

    /// The screen: `height` rows of 160 colour register values. Exact when the last frame was
    /// drawn (see [`Console::set_drawing`]); [`Console::screen_exact`] always is.
    pub fn screen(&self) -> &[u8] {
        self.bus.tia.screen()
    }

    /// The screen, drawing the last frame now if it was emulated without drawing.
    pub fn screen_exact(&mut self) -> &[u8] {
        self.bus.tia.screen_exact()
    }

    /// Whether the frames that start from now on are drawn (the default). Frames nobody looks
    /// at can be emulated without drawing, exactly otherwise (see [`crate::tia::Tia::set_drawing`]).
    pub fn set_drawing(&mut self, draw: bool) {
        self.bus.tia.set_drawing(draw);
    }

    /// Whether the last frame was drawn, i.e. [`Console::screen`] shows it.
    pub fn frame_drawn(&self) -> bool {
        self.bus.tia.frame_drawn()
    }

    pub fn ram(&self) -> &[u8; 128] {
        &self.bus.riot.ram
    }

    pub fn input_mut(&mut self) -> &mut Input {
        &mut self.bus.input
    }

    pub fn input(&self) -> &Input {
        &self.bus.input
    }
}
