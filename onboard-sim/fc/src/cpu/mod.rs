//! What every Cortex-M4 has, whatever the board: SysTick, the stack, the fault
//! exceptions, and semihosting (a debugger's or emulator's host calls).

pub mod fault;
pub mod semihosting;
pub mod stack;
pub mod systick;
