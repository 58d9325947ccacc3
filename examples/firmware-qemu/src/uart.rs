//! UART0 of QEMU's `mps2-an386`: an ARM CMSDK APB UART at 0x4000_4000,
//! polled. QEMU moves a byte the moment it is written or, for reception,
//! the moment the receive register is empty again, so no byte is dropped
//! and the baud divisor sets no speed (only the value QEMU requires).

use core::ptr::{read_volatile, write_volatile};

/// UART0's registers.
const BASE: usize = 0x4000_4000;
const DATA: usize = BASE;
const STATE: usize = BASE + 0x04;
const CTRL: usize = BASE + 0x08;
const BAUDDIV: usize = BASE + 0x10;
/// STATE: the transmit register is full.
const TX_FULL: u32 = 1 << 0;
/// STATE: a received byte waits.
const RX_FULL: u32 = 1 << 1;
/// CTRL: transmitter and receiver on.
const TX_RX_ENABLE: u32 = 0b11;
/// The smallest divisor the CMSDK UART accepts.
const MIN_BAUDDIV: u32 = 16;

/// UART0, polled.
#[derive(Debug)]
pub struct Uart {
    /// Bytes received.
    pub rx_bytes: u64,
    /// Bytes sent.
    pub tx_bytes: u64,
}

impl Uart {
    /// Turns UART0 on. Only one may exist: it owns the registers.
    pub fn take() -> Self {
        // SAFETY: the registers are UART0's, mapped on this machine; this
        // program makes one `Uart`, from `main`, before anything else
        // touches them.
        unsafe {
            write_volatile(BAUDDIV as *mut u32, MIN_BAUDDIV);
            write_volatile(CTRL as *mut u32, TX_RX_ENABLE);
        }
        Self {
            rx_bytes: 0,
            tx_bytes: 0,
        }
    }

    /// A received byte, if one waits.
    pub fn read(&mut self) -> Option<u8> {
        // SAFETY: UART0's status and data registers (see `take`); reading
        // DATA takes the waiting byte.
        unsafe {
            if read_volatile(STATE as *const u32) & RX_FULL == 0 {
                return None;
            }
            self.rx_bytes += 1;
            Some(read_volatile(DATA as *const u32) as u8)
        }
    }

    /// Sends `bytes`, waiting while the transmit register is full.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            // SAFETY: UART0's status and data registers (see `take`).
            unsafe {
                while read_volatile(STATE as *const u32) & TX_FULL != 0 {}
                write_volatile(DATA as *mut u32, u32::from(b));
            }
        }
        self.tx_bytes += bytes.len() as u64;
    }
}
