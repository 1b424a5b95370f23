//! Board support for QEMU mps2-an386 (the real board will get its own module
//! with the same surface: `Uart`, `systick`, fault reporting).

pub mod fault;
pub mod stack;
pub mod systick;
pub mod uart;
