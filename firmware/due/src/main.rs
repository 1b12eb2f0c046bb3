//! Reference firmware of the hfm motor board: an Arduino DUE (SAM3X8E)
//! driving an H-bridge, speaking `hfm-protocol` (docs/protocol.md) on its
//! programming port at 115200 baud.
//!
//! All protocol behaviour (acks, limits, the 50 ms watchdog, sequence
//! sessions) is `hfm_protocol::board::Board`, the state machine the virtual
//! rig runs in the host tests; this file only connects it to the hardware:
//! UART bytes in, replies out through a ring buffer, a microsecond clock on
//! SysTick (torque pulses of `SetTorquePulse` end within a loop pass; the PWM
//! duty changes at the next 50 µs PWM period),
//! `Status` on every change and every 100 ms, `Telemetry` after each accepted
//! `SetTorque` (no encoder or current sense here: zeros), and the torque as a
//! PWM duty with a direction pin and a bridge enable that is low whenever the
//! board is disabled. A panic, or a main loop hung for about 1 s (hardware
//! watchdog), ends with the bridge off.
//!
//! NOT TESTED ON HARDWARE (see `sam3x`). Build: `cargo build --release` in
//! `firmware/due` (target thumbv7m-none-eabi); flash the binary with `bossac`
//! as the Arduino IDE does.
#![no_std]
#![no_main]

mod sam3x;

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::{entry, exception};
use hfm_protocol::board::Board;
use hfm_protocol::{encode, Message, MAX_FRAME_LEN};

/// Largest torque the firmware ever accepts, µN m (`ConfigureLimits` may
/// only lower it). Set for your motor.
const CEILING_UNM: u32 = 300_000;
/// Torque at 100 % duty, µN m: the motor's torque constant times the stall
/// current at the supply voltage. CALIBRATE for your motor and supply.
const FULL_SCALE_UNM: u32 = 400_000;
/// Serial rate of the programming port.
const BAUD: u32 = 115_200;

/// Milliseconds since boot (SysTick).
static MILLIS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    MILLIS.fetch_add(1, Ordering::Relaxed);
}

/// Bytes waiting for the UART transmitter.
struct TxRing {
    buf: [u8; 256],
    head: usize,
    len: usize,
}

impl TxRing {
    /// Queues a frame; dropped whole if it does not fit (the host counts
    /// the missing ack), like a UART with nobody reading.
    fn push(&mut self, message: &Message, seq: u16) {
        let mut wire = [0u8; MAX_FRAME_LEN];
        let Ok(n) = encode(message, seq, &mut wire) else {
            return;
        };
        if self.len + n > self.buf.len() {
            return;
        }
        for &b in &wire[..n] {
            let i = (self.head + self.len) % self.buf.len();
            self.buf[i] = b;
            self.len += 1;
        }
    }

    /// Hands the next byte to the UART if it takes one.
    fn drain(&mut self) {
        if self.len > 0 && sam3x::uart_ready() {
            sam3x::uart_write(self.buf[self.head]);
            self.head = (self.head + 1) % self.buf.len();
            self.len -= 1;
        }
    }
}

/// Microseconds since boot on a wrapping `u32` clock: the SysTick count of
/// milliseconds plus the part of the current one (the counter counts down
/// from `MCK / 1000 - 1`); read twice around a millisecond's turn.
fn micros() -> u32 {
    const PER_MS: u32 = sam3x::MCK_HZ / 1000;
    loop {
        let ms = MILLIS.load(Ordering::Relaxed);
        let left = SYST::get_current();
        if MILLIS.load(Ordering::Relaxed) == ms {
            let into = (PER_MS - 1 - left.min(PER_MS - 1)) / (sam3x::MCK_HZ / 1_000_000);
            return ms.wrapping_mul(1000).wrapping_add(into);
        }
    }
}

/// The PWM duty for a torque: |tau| / full scale of the period.
fn duty(torque_unm: i32) -> u32 {
    let t = u64::from(torque_unm.unsigned_abs());
    (t * u64::from(sam3x::PWM_PERIOD) / u64::from(FULL_SCALE_UNM)) as u32
}

#[entry]
fn main() -> ! {
    sam3x::init_watchdog();
    sam3x::init_clock();
    sam3x::init_motor();
    sam3x::init_uart(BAUD);
    let mut core = cortex_m::Peripherals::take().expect("first take");
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(sam3x::MCK_HZ / 1000 - 1);
    core.SYST.clear_current();
    core.SYST.enable_interrupt();
    core.SYST.enable_counter();

    let mut board = Board::new(CEILING_UNM);
    let mut tx = TxRing {
        buf: [0; 256],
        head: 0,
        len: 0,
    };
    let mut seq: u16 = 0;
    let next = |s: &mut u16| {
        *s = s.wrapping_add(1);
        *s
    };
    loop {
        sam3x::feed_watchdog();
        let now = micros();
        while let Some(b) = sam3x::uart_read() {
            if let Some(event) = board.on_byte(b, now) {
                tx.push(&event.reply, next(&mut seq));
                if event.applied.is_some() {
                    let telemetry = Message::Telemetry {
                        angle_urad: 0,
                        rate_mrad_s: 0,
                        current_mA: 0,
                    };
                    tx.push(&telemetry, next(&mut seq));
                }
            }
        }
        // The watchdog's Status goes out at once; then the regular reports
        // (on every change, at least every 100 ms).
        if let Some(status) = board.tick(now) {
            tx.push(&status, next(&mut seq));
        }
        if let Some(status) = board.status_due(now) {
            tx.push(&status, next(&mut seq));
        }
        let tau = board.torque_uNm();
        sam3x::set_motor(duty(tau), tau < 0, board.enabled() && tau != 0);
        tx.drain();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Bridge off, zero duty; the hardware watchdog then resets the board
    // (boot state: disabled).
    sam3x::set_motor(0, false, false);
    loop {
        cortex_m::asm::nop();
    }
}
