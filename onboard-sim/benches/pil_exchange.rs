//! Where the processor-in-the-loop time goes (docs/PERFORMANCE.md, "PIL at the wall
//! clock"), on both boards and both channels, beside the same flight in process.
//!
//! `cargo build -p hexa-fc --target thumbv7em-none-eabihf --profile fc` first, then
//! `cargo bench -p hexa-sim --bench pil_exchange`:
//! - `echo_{board}_{channel}_{n}B`: one frame of an n-byte echo to the MCU and back
//!   (n = 1, 100, 254): the channel's cost per frame and per byte, with no firmware
//!   step in it.
//! - `hover_1s_{board}_{channel}`: one simulated second of a seeded hover in Tracking
//!   with the firmware on the MCU (1000 exchanges of about 14 bytes down and 75 up);
//!   real-time factor = 1 s / time per iteration.
//! - `hover_1s_native`: the same second with the firmware in this process (`f64`): the
//!   plant's and the host's share, the baseline the PIL figures are compared against.
//! - `echo_mps2_shm_{n}B`: the same echo over QEMU's host memory backend (the mps2's
//!   PSRAM as a shared file, both sides spinning on a sequence number), the third
//!   channel considered; its image is the `shm_echo` example (`cargo build -p hexa-fc
//!   --example shm_echo --target thumbv7em-none-eabihf --profile fc`).
//!
//! Without the images or `qemu-system-arm` only the native figure is measured.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_protocol::{FlightMode, Link, TokenId};
use hexa_sim::fc::FlightController;
use hexa_sim::params::CameraMode;
use hexa_sim::pil::{Board, Channel, PilOptions, QemuFc};
use hexa_sim::{Vehicle, VehicleConfig};

fn config() -> VehicleConfig {
    let mut c = VehicleConfig {
        seed: 7,
        ..VehicleConfig::default()
    };
    c.sensors.camera = CameraMode::Model;
    c
}

/// One simulated second with a station's 10 Hz heartbeat, as `hexa-sim run` flies it.
fn second<F: FlightController>(v: &mut Vehicle<F>, seq: &mut i32, sink: &mut Vec<u8>) {
    let mut hb = Vec::new();
    for step in 0..1000 {
        if step % 100 == 0 {
            hb.clear();
            hexa_protocol::push_token(&mut hb, Link::Uplink, TokenId::Heartbeat, *seq, true)
                .expect("a heartbeat fits");
            *seq = seq.wrapping_add(1).max(0);
            v.receive(&hb);
        }
        v.step();
        v.take_transmitted(sink);
        sink.clear();
    }
}

/// Taken off and holding in Tracking, whatever flies it.
fn hovering<F: FlightController>(mut v: Vehicle<F>, seq: &mut i32) -> Vehicle<F> {
    let mut sink = Vec::new();
    second(&mut v, seq, &mut sink);
    v.receive(b"Ct1;");
    for _ in 0..9 {
        second(&mut v, seq, &mut sink);
    }
    assert_eq!(v.report().state, FlightMode::Tracking);
    v
}

fn options(board: Board, channel: Channel) -> Option<PilOptions> {
    let c = config();
    let mut o = PilOptions::new(board, c.firmware.attitude_estimator, c.link);
    o.channel = channel;
    if !o.image.is_file() {
        eprintln!(
            "SKIPPED {board}: no image at {} (build it first)",
            o.image.display()
        );
        return None;
    }
    Some(o)
}

fn name(channel: Channel) -> &'static str {
    match channel {
        Channel::Semihosting => "semihosting",
        Channel::Uart => "uart",
    }
}

fn bench(c: &mut Criterion) {
    let (mut seq, mut sink) = (0, Vec::new());
    let mut native = hovering(Vehicle::new(&config()).expect("valid"), &mut seq);
    c.bench_function("hover_1s_native", |b| {
        b.iter(|| {
            second(&mut native, &mut seq, &mut sink);
            black_box(native.truth())
        })
    });
    for board in [Board::Mps2, Board::F405] {
        for channel in [Channel::Semihosting, Channel::Uart] {
            let Some(o) = options(board, channel) else {
                continue;
            };
            let mut fc = match QemuFc::start(&o) {
                Ok(fc) => fc,
                Err(e) => {
                    eprintln!("SKIPPED {board}: {e}");
                    continue;
                }
            };
            for n in [1usize, 100, 254] {
                let payload = vec![0x5Au8; n];
                c.bench_function(&format!("echo_{board}_{}_{n}B", name(channel)), |b| {
                    b.iter(|| fc.echo(black_box(&payload)).expect("echo"))
                });
            }
            drop(fc);
            let Ok(fc) = QemuFc::start(&o) else { continue };
            let mut v = hovering(Vehicle::with_fc(&config(), fc).expect("valid"), &mut seq);
            c.bench_function(&format!("hover_1s_{board}_{}", name(channel)), |b| {
                b.iter(|| {
                    second(&mut v, &mut seq, &mut sink);
                    black_box(v.truth())
                })
            });
            assert_eq!(v.fc().failure(), None);
            assert_eq!(v.report().state, FlightMode::Tracking, "still holding");
        }
    }
}

/// The shared-memory echo: QEMU with the mps2's PSRAM on a file in /dev/shm, mapped
/// here too (layout in `onboard-sim/fc/examples/shm_echo.rs`).
fn shared_memory(c: &mut Criterion) {
    use std::ptr::{read_volatile, write_volatile};
    use std::sync::atomic::{Ordering, fence};
    let image = Board::Mps2
        .default_image()
        .with_file_name("examples")
        .join("shm_echo");
    if !image.is_file() {
        eprintln!("SKIPPED shared memory: no image at {}", image.display());
        return;
    }
    const SIZE: usize = 16 << 20;
    let path = std::path::PathBuf::from(format!("/dev/shm/hexa-shm-echo-{}", std::process::id()));
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .open(&path)
        .expect("the backing file");
    file.set_len(SIZE as u64).expect("16 MiB");
    let child = std::process::Command::new("qemu-system-arm")
        .args(["-M", "mps2-an386,memory-backend=psram", "-display", "none"])
        .args(["-monitor", "none", "-serial", "null", "-icount", "shift=0"])
        .arg("-object")
        .arg(format!(
            "memory-backend-file,id=psram,size=16M,mem-path={},share=on",
            path.display()
        ))
        .arg("-kernel")
        .arg(&image)
        .spawn();
    let Ok(child) = child else {
        eprintln!("SKIPPED shared memory: no qemu-system-arm");
        return;
    };
    // The guest spins at 100 % of a core: it must not outlive a failed measurement.
    struct Reap(std::process::Child, std::path::PathBuf);
    impl Drop for Reap {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
            let _ = std::fs::remove_file(&self.1);
        }
    }
    let _qemu = Reap(child, path.clone());
    // SAFETY: a fresh shared mapping of a file of SIZE bytes, unmapped below; the only
    // other party is the guest, which writes only its answer half.
    let base = unsafe {
        nix::sys::mman::mmap(
            None,
            std::num::NonZeroUsize::new(SIZE).expect("non-zero"),
            nix::sys::mman::ProtFlags::PROT_READ | nix::sys::mman::ProtFlags::PROT_WRITE,
            nix::sys::mman::MapFlags::MAP_SHARED,
            &file,
            0,
        )
        .expect("mmap")
    };
    let at = |offset: usize| base.as_ptr().cast::<u8>().wrapping_add(offset);
    let mut seq = 0u32;
    let mut echo = |payload: &[u8]| {
        seq += 1;
        // SAFETY: inside the mapping; u32 offsets are 4-aligned.
        unsafe {
            for (i, b) in payload.iter().enumerate() {
                write_volatile(at(8 + i), *b);
            }
            write_volatile(at(4).cast::<u32>(), payload.len() as u32);
            fence(Ordering::SeqCst);
            write_volatile(at(0).cast::<u32>(), seq);
            let deadline = std::time::Instant::now() + Duration::from_secs(10);
            while read_volatile(at(0x200).cast::<u32>()) != seq {
                assert!(std::time::Instant::now() < deadline, "no answer");
                std::hint::spin_loop();
            }
            fence(Ordering::SeqCst);
            assert_eq!(
                read_volatile(at(0x200 + 8 + payload.len() / 2)),
                payload[payload.len() / 2]
            );
        }
    };
    // The guest boots while we wait for its first answer.
    echo(&[1]);
    for n in [1usize, 100, 254] {
        let payload = vec![0x5Au8; n];
        c.bench_function(&format!("echo_mps2_shm_{n}B"), |b| {
            b.iter(|| echo(black_box(&payload)))
        });
    }
    // SAFETY: the mapping made above, no longer used.
    let _ = unsafe { nix::sys::mman::munmap(base, SIZE) };
}

criterion_group! {
    name = benches;
    // A simulated second over the UART takes one to two seconds of wall time.
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    targets = bench, shared_memory
}
criterion_main!(benches);
