#![no_main]
use libfuzzer_sys::fuzz_target;
mod check;

fuzz_target!(|data: &[u8]| check::check(hexa_protocol::Decoder::downlink(), data));
