//! RGB-D frames on disk (SPEC §8): `NNN_rgb.png` (8-bit RGB) beside `NNN_depth.png`
//! (16-bit grey, mm, 0 = no reading), the format `hexa-sim vision render` writes and
//! `hexa-sim vision detect` reads — recorded from a real Kinect or rendered by the plant.

use std::path::{Path, PathBuf};

use image::{ImageBuffer, Luma, Rgb};

use crate::hal::RgbdFrame;

#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("{path}: {found} image, expected {expected}")]
    Format {
        path: PathBuf,
        found: String,
        expected: &'static str,
    },
    #[error("frame {name}: RGB is {rgb_w}×{rgb_h}, depth is {depth_w}×{depth_h}")]
    SizeMismatch {
        name: String,
        rgb_w: u32,
        rgb_h: u32,
        depth_w: u32,
        depth_h: u32,
    },
    #[error("frame {name}: {which} is missing")]
    Missing { name: String, which: &'static str },
}

/// One frame's two files, by its name (the `NNN` part).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct FramePair {
    pub name: String,
    pub rgb: Option<PathBuf>,
    pub depth: Option<PathBuf>,
}

/// Every `*_rgb.png` / `*_depth.png` in `dir`, paired by name, sorted by name. A name
/// with only one of the two is listed with the other `None` (reported per frame).
pub fn list(dir: &Path) -> Result<Vec<FramePair>, FrameError> {
    let io = |e: std::io::Error| FrameError::Io {
        path: dir.to_owned(),
        message: e.to_string(),
    };
    let mut pairs: std::collections::BTreeMap<String, FramePair> = Default::default();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        let Some(file) = path.file_name().and_then(|f| f.to_str()) else {
            continue;
        };
        let (name, is_rgb) = if let Some(n) = file.strip_suffix("_rgb.png") {
            (n, true)
        } else if let Some(n) = file.strip_suffix("_depth.png") {
            (n, false)
        } else {
            continue;
        };
        let pair = pairs.entry(name.to_owned()).or_insert_with(|| FramePair {
            name: name.to_owned(),
            rgb: None,
            depth: None,
        });
        if is_rgb {
            pair.rgb = Some(path.clone());
        } else {
            pair.depth = Some(path.clone());
        }
    }
    Ok(pairs.into_values().collect())
}

/// Read one pair into a frame.
pub fn read(pair: &FramePair) -> Result<RgbdFrame, FrameError> {
    let missing = |which| FrameError::Missing {
        name: pair.name.clone(),
        which,
    };
    let rgb_path = pair
        .rgb
        .as_deref()
        .ok_or_else(|| missing("the RGB image"))?;
    let depth_path = pair
        .depth
        .as_deref()
        .ok_or_else(|| missing("the depth image"))?;
    let open = |path: &Path| {
        image::open(path).map_err(|e| FrameError::Io {
            path: path.to_owned(),
            message: e.to_string(),
        })
    };
    let rgb = open(rgb_path)?;
    let rgb = match rgb {
        image::DynamicImage::ImageRgb8(i) => i,
        other => {
            return Err(FrameError::Format {
                path: rgb_path.to_owned(),
                found: format!("{:?}", other.color()),
                expected: "8-bit RGB",
            });
        }
    };
    let depth = match open(depth_path)? {
        image::DynamicImage::ImageLuma16(i) => i,
        other => {
            return Err(FrameError::Format {
                path: depth_path.to_owned(),
                found: format!("{:?}", other.color()),
                expected: "16-bit grey (mm)",
            });
        }
    };
    if rgb.dimensions() != depth.dimensions() {
        return Err(FrameError::SizeMismatch {
            name: pair.name.clone(),
            rgb_w: rgb.width(),
            rgb_h: rgb.height(),
            depth_w: depth.width(),
            depth_h: depth.height(),
        });
    }
    Ok(RgbdFrame {
        width: rgb.width() as usize,
        height: rgb.height() as usize,
        rgb: rgb.into_raw(),
        depth_mm: depth.into_raw(),
    })
}

/// Write `dir/NAME_rgb.png` and `dir/NAME_depth.png`.
pub fn write(dir: &Path, name: &str, frame: &RgbdFrame) -> Result<(), FrameError> {
    let bad = |path: &Path, message: String| FrameError::Io {
        path: path.to_owned(),
        message,
    };
    let (w, h) = (frame.width as u32, frame.height as u32);
    let rgb_path = dir.join(format!("{name}_rgb.png"));
    let rgb: ImageBuffer<Rgb<u8>, &[u8]> = ImageBuffer::from_raw(w, h, frame.rgb.as_slice())
        .ok_or_else(|| bad(&rgb_path, "RGB buffer does not match the size".into()))?;
    rgb.save(&rgb_path)
        .map_err(|e| bad(&rgb_path, e.to_string()))?;
    let depth_path = dir.join(format!("{name}_depth.png"));
    let depth: ImageBuffer<Luma<u16>, &[u16]> =
        ImageBuffer::from_raw(w, h, frame.depth_mm.as_slice())
            .ok_or_else(|| bad(&depth_path, "depth buffer does not match the size".into()))?;
    depth
        .save(&depth_path)
        .map_err(|e| bad(&depth_path, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_survives_the_round_trip_and_bad_pairs_are_named() {
        let dir = std::env::temp_dir().join(format!("hexa-frames-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let mut f = RgbdFrame::blank(8, 4);
        for (i, b) in f.rgb.iter_mut().enumerate() {
            *b = (i * 7 % 256) as u8;
        }
        for (i, d) in f.depth_mm.iter_mut().enumerate() {
            *d = 800 + i as u16 * 100;
        }
        write(&dir, "000", &f).expect("write");
        std::fs::write(dir.join("001_rgb.png"), b"not a png").expect("write");
        let pairs = list(&dir).expect("list");
        assert_eq!(pairs.len(), 2);
        assert_eq!(read(&pairs[0]).expect("read"), f);
        let e = read(&pairs[1]).expect_err("no depth");
        assert!(
            e.to_string().contains("001: the depth image is missing"),
            "{e}"
        );
        std::fs::write(dir.join("001_depth.png"), b"").expect("write");
        let pairs = list(&dir).expect("list");
        assert!(read(&pairs[1]).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
