//! The few SAM3X8E peripherals the board uses, at register level.
//!
//! Addresses and bit positions are those of the Atmel SAM3X/SAM3A datasheet
//! (doc. 11057), chapters PMC (28), EEFC (18), WDT (15), PIO (31), UART (34)
//! and PWM (38). Pins are the Arduino DUE's: the programming port's UART on
//! PA8/PA9 (through the board's USB-serial bridge), H-bridge PWM on D7 =
//! PC23 (PWML6, peripheral B), direction on D8 = PC22, bridge enable on
//! D9 = PC21.
//!
//! NOT TESTED ON HARDWARE: built by CI for `thumbv7m-none-eabi`, never run
//! here. Check the PWM polarity and the bridge wiring on the bench with the
//! motor disconnected before the first run.

use core::ptr::{read_volatile, write_volatile};

/// Master clock after [`init_clock`], Hz.
pub const MCK_HZ: u32 = 84_000_000;

const PMC: usize = 0x400E_0600;
const PMC_PCER0: usize = PMC + 0x10;
const PMC_PCER1: usize = PMC + 0x100;
const CKGR_MOR: usize = PMC + 0x20;
const CKGR_PLLAR: usize = PMC + 0x28;
const PMC_MCKR: usize = PMC + 0x30;
const PMC_SR: usize = PMC + 0x68;
const EEFC0_FMR: usize = 0x400E_0A00;
const EEFC1_FMR: usize = 0x400E_0C00;
const WDT_CR: usize = 0x400E_1A50;
const WDT_MR: usize = 0x400E_1A54;
const PIOA: usize = 0x400E_0E00;
const PIOC: usize = 0x400E_1200;
const UART: usize = 0x400E_0800;
const PWM: usize = 0x4009_4000;

// Peripheral identifiers (datasheet Table 9-1).
const ID_UART: u32 = 8;
const ID_PIOA: u32 = 11;
const ID_PIOC: u32 = 13;
const ID_PWM: u32 = 36;

// PIO register offsets.
const PIO_PER: usize = 0x00;
const PIO_PDR: usize = 0x04;
const PIO_OER: usize = 0x10;
const PIO_SODR: usize = 0x30;
const PIO_CODR: usize = 0x34;
const PIO_PUER: usize = 0x64;
const PIO_ABSR: usize = 0x70;

const PA8_URXD: u32 = 1 << 8;
const PA9_UTXD: u32 = 1 << 9;
const PC21_ENABLE: u32 = 1 << 21;
const PC22_DIR: u32 = 1 << 22;
const PC23_PWML6: u32 = 1 << 23;

/// PWM channel on D7 and its period in MCK cycles: 84 MHz / 4200 = 20 kHz.
const PWM_CH: usize = 6;
/// PWM period, MCK cycles.
pub const PWM_PERIOD: u32 = 4200;

fn write(addr: usize, value: u32) {
    // SAFETY: `addr` is one of the peripheral registers above (aligned,
    // always mapped on the SAM3X8E); writing it has no memory effect.
    unsafe { write_volatile(addr as *mut u32, value) }
}

fn read(addr: usize) -> u32 {
    // SAFETY: as in `write`.
    unsafe { read_volatile(addr as *const u32) }
}

fn wait(addr: usize, mask: u32) {
    while read(addr) & mask == 0 {}
}

/// 84 MHz from the 12 MHz crystal through PLLA (x14, /2), flash wait states
/// first (datasheet 28.2.14 and the DUE's reference start-up).
pub fn init_clock() {
    // 4 wait states for 84 MHz (FWS field, bits 8..11).
    write(EEFC0_FMR, 4 << 8);
    write(EEFC1_FMR, 4 << 8);
    const KEY: u32 = 0x37 << 16;
    const MOSCXTEN: u32 = 1;
    const MOSCRCEN: u32 = 1 << 3;
    const MOSCXTST: u32 = 8 << 8;
    const MOSCSEL: u32 = 1 << 24;
    // Crystal on, then select it.
    write(CKGR_MOR, KEY | MOSCXTST | MOSCRCEN | MOSCXTEN);
    wait(PMC_SR, 1); // MOSCXTS
    write(CKGR_MOR, KEY | MOSCXTST | MOSCRCEN | MOSCXTEN | MOSCSEL);
    wait(PMC_SR, 1 << 16); // MOSCSELS
    const CSS_MAIN: u32 = 1;
    const CSS_PLLA: u32 = 2;
    const PRES_2: u32 = 1 << 4;
    write(PMC_MCKR, (read(PMC_MCKR) & !0x3) | CSS_MAIN);
    wait(PMC_SR, 1 << 3); // MCKRDY
                          // PLLA = 12 MHz * (MULA + 1) / DIVA = 168 MHz.
    const ONE: u32 = 1 << 29;
    write(CKGR_PLLAR, ONE | (13 << 16) | (0x3F << 8) | 1);
    wait(PMC_SR, 1 << 1); // LOCKA
    write(PMC_MCKR, PRES_2 | CSS_MAIN);
    wait(PMC_SR, 1 << 3);
    write(PMC_MCKR, PRES_2 | CSS_PLLA);
    wait(PMC_SR, 1 << 3);
}

/// The hardware watchdog as a backstop for a hung main loop: a reset after
/// about 1 s without [`feed_watchdog`] (slow clock / 128 = 256 Hz, WDV = 256).
/// The mode register is write-once after reset.
pub fn init_watchdog() {
    const WDV: u32 = 256;
    const WDRSTEN: u32 = 1 << 13;
    write(WDT_MR, WDV | WDRSTEN | (WDV << 16) | (1 << 28) | (1 << 29));
}

/// Restarts the hardware watchdog.
pub fn feed_watchdog() {
    write(WDT_CR, (0xA5 << 24) | 1);
}

/// UART on PA8/PA9 at `baud`, 8N1.
pub fn init_uart(baud: u32) {
    write(PMC_PCER0, (1 << ID_UART) | (1 << ID_PIOA) | (1 << ID_PIOC));
    write(
        PIOA + PIO_ABSR,
        read(PIOA + PIO_ABSR) & !(PA8_URXD | PA9_UTXD),
    );
    write(PIOA + PIO_PDR, PA8_URXD | PA9_UTXD);
    write(PIOA + PIO_PUER, PA8_URXD);
    write(UART, (1 << 2) | (1 << 3) | (1 << 8)); // RSTRX, RSTTX, RSTSTA
    write(UART + 0x0C, 0xFFFF_FFFF); // IDR: no interrupts
    write(UART + 0x04, 4 << 9); // MR: no parity, normal mode
    write(UART + 0x20, (MCK_HZ + 8 * baud) / (16 * baud)); // BRGR, rounded
    write(UART, (1 << 4) | (1 << 6)); // RXEN, TXEN
}

/// A received byte, if one is waiting. Overrun and framing errors are
/// cleared; the decoder then sees a damaged frame and drops it.
pub fn uart_read() -> Option<u8> {
    let sr = read(UART + 0x14);
    if sr & ((1 << 5) | (1 << 6)) != 0 {
        write(UART, 1 << 8); // RSTSTA
    }
    (sr & 1 != 0).then(|| read(UART + 0x18) as u8)
}

/// Whether the transmitter takes a byte now.
pub fn uart_ready() -> bool {
    read(UART + 0x14) & (1 << 1) != 0
}

/// Sends a byte (call when [`uart_ready`]).
pub fn uart_write(b: u8) {
    write(UART + 0x1C, u32::from(b));
}

/// The H-bridge pins: bridge disabled, direction low, PWM at 0 duty.
pub fn init_motor() {
    write(PIOC + PIO_CODR, PC21_ENABLE | PC22_DIR);
    write(PIOC + PIO_OER, PC21_ENABLE | PC22_DIR);
    write(PIOC + PIO_PER, PC21_ENABLE | PC22_DIR);
    write(PMC_PCER1, 1 << (ID_PWM - 32));
    let ch = PWM + 0x200 + PWM_CH * 0x20;
    write(PWM + 0x08, 1 << PWM_CH); // DIS
    write(ch, 0); // CMR: MCK, left aligned, CPOL 0
    write(ch + 0x0C, PWM_PERIOD); // CPRD
    write(ch + 0x04, 0); // CDTY
    write(PIOC + PIO_ABSR, read(PIOC + PIO_ABSR) | PC23_PWML6); // peripheral B
    write(PIOC + PIO_PDR, PC23_PWML6);
    write(PWM + 0x04, 1 << PWM_CH); // ENA
}

/// Drives the bridge: `duty` in PWM cycles (at most [`PWM_PERIOD`]), the
/// direction, and the bridge enable (off: the motor coasts whatever the PWM).
pub fn set_motor(duty: u32, reverse: bool, enable: bool) {
    let ch = PWM + 0x200 + PWM_CH * 0x20;
    write(ch + 0x08, duty.min(PWM_PERIOD)); // CDTYUPD: takes effect next period
    write(PIOC + if reverse { PIO_SODR } else { PIO_CODR }, PC22_DIR);
    write(PIOC + if enable { PIO_SODR } else { PIO_CODR }, PC21_ENABLE);
}
