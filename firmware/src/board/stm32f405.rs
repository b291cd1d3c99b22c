//! The STM32F405RG (Cortex-M4F, 168 MHz, 1 MiB flash, 192 KiB RAM): the
//! MCU of ODrive v3.x and of many motor boards, and of QEMU's
//! `netduinoplus2` machine. Registers through the `stm32f4` peripheral
//! access crate (stm32-rs; see `firmware/README.md` for why not the HAL).
//!
//! - Clock: the 8 MHz crystal (HSE, as on ODrive v3.x; another crystal
//!   changes PLL M) through the main PLL to
//!   168 MHz (M 8, N 336, P 2, Q 7), AHB 168 MHz, APB1 42 MHz, APB2 84 MHz,
//!   flash 5 wait states with prefetch and caches. QEMU does not model the
//!   RCC (it reads as zero): [`Platform::detect`] sees that silicon's
//!   HSIRDY, set from reset, reads 0, and skips the set-up (QEMU's CPU runs
//!   at a fixed 168 MHz). That is the one difference between QEMU and a
//!   board; the ELF is the same.
//! - Link: USART2, TX on PA2, RX on PA3 (AF7),
//!   1 000 000 baud 8N1 (BRR 2.625 at 42 MHz: exact). Its RXNE interrupt
//!   (IRQ 38) moves each byte into the shared ring buffer
//!   ([`super::rx_ring`]); transmission polls TXE.
//! - Torque output: TIM3 channels 1 and 2 (PB4, PB5, AF2), 20 kHz PWM,
//!   duty `1/2 + tau / (2 TORQUE_FULL_SCALE_NM)` per joint, clamped to
//!   0-100 %, 50 % for zero torque and for a non-finite value: the input
//!   of an external motor driver (locked anti-phase or an RC-style
//!   current command). ODrive's own power stage (TIM1/TIM8, FOC) is not
//!   driven here.
//! - Time base: SysTick on the 168 MHz core clock ([`super::systick`],
//!   [`super::clock`]).
//! - Step timing ([`DwtOrSysTick`]): the DWT cycle counter when it counts
//!   (silicon: CPU cycles), else SysTick ticks (QEMU 7.2 models no DWT; at
//!   256 ns per instruction under `-icount shift=8`, 43.008 ticks per
//!   instruction).

use core::ptr::write_volatile;

use cortex_m::peripheral::{DWT, NVIC};
use stm32f4::stm32f405::{self as pac, interrupt, Interrupt};

use super::clock::{Clock, Timing};
use super::{rx_ring, systick, Board, StepCounter};
use crate::semihost;

/// The core and SysTick clock, Hz (the PLL's output on a board; QEMU's
/// fixed CPU clock).
pub const SYSCLK_HZ: u32 = 168_000_000;

/// The link's bit rate.
pub const BAUD: u32 = 1_000_000;

/// APB1's clock on the board (USART2's clock), Hz.
const APB1_HZ: u32 = 42_000_000;

/// USART2 BRR for [`BAUD`] (16x oversampling): USARTDIV x 16 = 42e6 / 1e6
/// = 42, mantissa 2, fraction 10: exact.
const USART2_BRR: u16 = (APB1_HZ / BAUD) as u16;
const _: () = assert!(
    APB1_HZ.is_multiple_of(BAUD),
    "the baud rate must divide APB1 exactly"
);

/// TIM3's clock on the board: APB1 x 2 = 84 MHz.
const TIM3_CLK_HZ: u32 = 84_000_000;
/// PWM frequency of the torque outputs.
const PWM_HZ: u32 = 20_000;
/// TIM3 auto-reload: one PWM period is `PWM_TOP + 1` timer ticks.
const PWM_TOP: u16 = (TIM3_CLK_HZ / PWM_HZ - 1) as u16;

/// The torque at 100 % duty (and minus it at 0 %), N m.
pub const TORQUE_FULL_SCALE_NM: f32 = 200.0;

/// TIM3 CCR1/CCR2 addresses, for the torque output from any context.
const TIM3_CCR1: usize = 0x4000_0434;
const TIM3_CCR2: usize = 0x4000_0438;

/// What this chip is running on, found out once at boot.
#[derive(Clone, Copy)]
pub struct Platform {
    /// The RCC is modelled, i.e. this is silicon, not QEMU.
    pub rcc: bool,
    /// The DWT cycle counter counts.
    pub cyccnt: bool,
}

impl Platform {
    /// Reads RCC_CR: on silicon HSI is on and ready from reset (HSIRDY =
    /// 1); QEMU's unmodelled RCC reads 0. Then enables the DWT cycle
    /// counter and checks that it advances.
    fn detect(rcc: &pac::RCC, dcb: &mut cortex_m::peripheral::DCB, dwt: &mut DWT) -> Self {
        let rcc_modelled = rcc.cr().read().hsirdy().bit_is_set();
        dcb.enable_trace();
        dwt.enable_cycle_counter();
        let a = DWT::cycle_count();
        cortex_m::asm::nop();
        cortex_m::asm::nop();
        let b = DWT::cycle_count();
        Self {
            rcc: rcc_modelled,
            cyccnt: a != b,
        }
    }
}

/// The board: USART2, SysTick, DWT and TIM3.
pub struct Stm32f405 {
    _private: (),
}

/// The step counter of [`Stm32f405`]: the DWT cycle counter when it
/// counts, else SysTick.
pub struct DwtOrSysTick {
    cyccnt: bool,
}

impl Timing for DwtOrSysTick {
    const SYSCLK_HZ: u32 = SYSCLK_HZ;

    fn cycles(&mut self) -> u32 {
        if self.cyccnt {
            DWT::cycle_count()
        } else {
            // The low 32 bits (wrap every 25.6 s at 168 MHz).
            systick::ticks() as u32
        }
    }

    fn step_counter(&self) -> StepCounter {
        if self.cyccnt {
            StepCounter::DwtCycles
        } else {
            StepCounter::SysTickTicks
        }
    }
}

/// 168 MHz from the 8 MHz HSE (only on silicon: every wait loop here
/// would spin forever on QEMU's RCC).
fn clocks_168mhz(rcc: &pac::RCC, flash: &pac::FLASH, pwr: &pac::PWR) {
    rcc.apb1enr().modify(|_, w| w.pwren().set_bit());
    // Voltage scale 1, needed above 144 MHz.
    pwr.cr().modify(|_, w| w.vos().set_bit());
    rcc.cr().modify(|_, w| w.hseon().set_bit());
    while rcc.cr().read().hserdy().bit_is_clear() {}
    rcc.pllcfgr().write(|w| {
        w.pllsrc().hse();
        // SAFETY: M 8, N 336, Q 7 are in the fields' valid ranges (2..=63,
        // 50..=432, 2..=15).
        unsafe {
            w.pllm().bits(8);
            w.plln().bits(336);
            w.pllq().bits(7);
        }
        w.pllp().div2()
    });
    rcc.cr().modify(|_, w| w.pllon().set_bit());
    while rcc.cr().read().pllrdy().bit_is_clear() {}
    flash.acr().modify(|_, w| {
        w.latency().ws5();
        w.prften().set_bit();
        w.icen().set_bit();
        w.dcen().set_bit()
    });
    rcc.cfgr().modify(|_, w| {
        w.hpre().div1();
        w.ppre1().div4();
        w.ppre2().div2()
    });
    rcc.cfgr().modify(|_, w| w.sw().pll());
    while !rcc.cfgr().read().sws().is_pll() {}
}

/// USART2 on PA2/PA3 with its receive interrupt, TIM3's PWM on PB4/PB5.
fn peripherals(dp: &pac::Peripherals) {
    dp.RCC.ahb1enr().modify(|_, w| {
        w.gpioaen().set_bit();
        w.gpioben().set_bit()
    });
    dp.RCC.apb1enr().modify(|_, w| {
        w.usart2en().set_bit();
        w.tim3en().set_bit()
    });
    // PA2 (TX), PA3 (RX): alternate function 7; PB4, PB5: AF2 (TIM3).
    dp.GPIOA.afrl().modify(|_, w| {
        w.afrl2().af7();
        w.afrl3().af7()
    });
    dp.GPIOA.pupdr().modify(|_, w| w.pupdr3().pull_up());
    dp.GPIOA.moder().modify(|_, w| {
        w.moder2().alternate();
        w.moder3().alternate()
    });
    dp.GPIOB.afrl().modify(|_, w| {
        w.afrl4().af2();
        w.afrl5().af2()
    });
    dp.GPIOB.moder().modify(|_, w| {
        w.moder4().alternate();
        w.moder5().alternate()
    });

    let tim = &dp.TIM3;
    tim.psc().write(|w| w.psc().set(0));
    tim.arr().write(|w| w.arr().set(PWM_TOP));
    tim.ccmr1_output().write(|w| {
        w.oc1m().pwm_mode1();
        w.oc1pe().set_bit();
        w.oc2m().pwm_mode1();
        w.oc2pe().set_bit()
    });
    tim.ccr1().write(|w| w.ccr().set(duty(0.0)));
    tim.ccr2().write(|w| w.ccr().set(duty(0.0)));
    tim.ccer().write(|w| {
        w.cc1e().set_bit();
        w.cc2e().set_bit()
    });
    tim.egr().write(|w| w.ug().set_bit());
    tim.cr1().write(|w| {
        w.arpe().set_bit();
        w.cen().set_bit()
    });

    let usart = &dp.USART2;
    usart.brr().write(|w| unsafe { w.bits(USART2_BRR) });
    usart.cr1().write(|w| {
        w.ue().set_bit();
        w.te().set_bit();
        w.re().set_bit();
        w.rxneie().set_bit()
    });
}

/// The compare value of a torque: 50 % duty at zero, clamped to
/// 0-100 %, 50 % for a non-finite torque.
fn duty(torque: f32) -> u16 {
    let u = if torque.is_finite() {
        (torque / TORQUE_FULL_SCALE_NM).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let top = f32::from(PWM_TOP) + 1.0;
    // `as` saturates: in 0..=PWM_TOP + 1 here.
    (top * 0.5 * (1.0 + u) + 0.5) as u16
}

impl Board for Stm32f405 {
    type Timing = DwtOrSysTick;

    /// Detects QEMU, sets the clocks up on silicon, starts USART2, TIM3
    /// and SysTick; call once. `None` if the device peripherals were
    /// taken.
    fn init(mut cp: cortex_m::Peripherals) -> Option<(Self, Clock<DwtOrSysTick>)> {
        let dp = pac::Peripherals::take()?;
        let platform = Platform::detect(&dp.RCC, &mut cp.DCB, &mut cp.DWT);
        if platform.rcc {
            clocks_168mhz(&dp.RCC, &dp.FLASH, &dp.PWR);
        }
        // Semihosting traps without a debugger on silicon: only under QEMU.
        semihost::set_available(!platform.rcc);
        peripherals(&dp);
        systick::start(cp.SYST);
        // SAFETY: the handler below only touches the ring buffer, in its
        // own critical section.
        unsafe { NVIC::unmask(Interrupt::USART2) };
        Some((
            Self { _private: () },
            Clock::new(DwtOrSysTick {
                cyccnt: platform.cyccnt,
            }),
        ))
    }

    fn read(&mut self, buf: &mut [u8]) -> usize {
        rx_ring::read(buf)
    }

    fn write(&mut self, bytes: &[u8]) {
        // SAFETY: USART2's registers, set up in `init`; only this writes DR.
        let usart = unsafe { &*pac::USART2::ptr() };
        for &b in bytes {
            while usart.sr().read().txe().bit_is_clear() {}
            usart.dr().write(|w| w.dr().set(u16::from(b)));
        }
    }

    fn set_torque(torque: [f32; crate::controllers::JOINTS]) {
        // SAFETY: TIM3's compare registers; written whole, here only (the
        // emergency stop comes through here too).
        unsafe {
            write_volatile(TIM3_CCR1 as *mut u32, u32::from(duty(torque[0])));
            write_volatile(TIM3_CCR2 as *mut u32, u32::from(duty(torque[1])));
        }
    }

    fn wait_for_input(&mut self) {
        rx_ring::wait_for_input();
    }

    fn rx_overruns(&self) -> u32 {
        rx_ring::overruns()
    }
}

/// Moves every byte USART2 holds into the ring buffer. Reading SR, then
/// DR, clears RXNE and a hardware overrun (ORE), which is counted.
#[interrupt]
fn USART2() {
    cortex_m::interrupt::free(|cs| {
        // SAFETY: USART2's registers; the main loop only writes DR.
        let usart = unsafe { &*pac::USART2::ptr() };
        loop {
            let sr = usart.sr().read();
            if sr.ore().bit_is_set() {
                rx_ring::count_lost();
            }
            if sr.rxne().bit_is_clear() {
                break;
            }
            rx_ring::push(cs, usart.dr().read().dr().bits() as u8);
        }
    });
}
