//! Connected components (8-connectivity) of a packed mask, by runs: each row's runs of
//! set pixels are read off the words with bit tricks, a run joins every run of the row
//! above that touches it or one of its corners (union–find), and each component's area,
//! centroid sums and bounding box are summed run by run. A frame's work grows with
//! the number of runs, not of pixels.

use super::morphology::BitMask;

/// A horizontal run of set pixels: `row`, columns `start ..= end`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Run {
    pub row: u16,
    pub start: u16,
    pub end: u16,
    /// Index of the run's component root in the run list (valid after labelling).
    pub label: u32,
}

/// One connected component.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Blob {
    /// Root run, which is the component's first run in raster order.
    pub root: u32,
    pub area: u32,
    /// Σ (2·col + 1) and Σ (2·row + 1) over its pixels: twice the sums of the pixel
    /// centres, kept integral.
    pub sum_2x: u64,
    pub sum_2y: u64,
    /// min col, min row, max col, max row.
    pub bbox: (u16, u16, u16, u16),
}

impl Blob {
    /// Centroid in pixels, pixel centres at col + 0.5, row + 0.5.
    pub fn centroid(&self) -> (f64, f64) {
        let n = 2.0 * f64::from(self.area);
        (self.sum_2x as f64 / n, self.sum_2y as f64 / n)
    }
}

/// Runs, union–find and blob statistics, reused every frame.
#[derive(Debug, Clone, Default)]
pub struct Labeller {
    runs: Vec<Run>,
    parent: Vec<u32>,
    /// Blob index of each root run (u32::MAX for non-roots).
    blob_of_root: Vec<u32>,
    blobs: Vec<Blob>,
}

impl Labeller {
    /// Label `mask`; the blobs are in raster order of their first pixel.
    pub fn label(&mut self, mask: &BitMask) -> &[Blob] {
        self.runs.clear();
        self.parent.clear();
        self.blobs.clear();
        let mut prev_row = 0..0;
        for row in 0..mask.height() {
            let first = self.runs.len();
            push_runs(mask.row(row), row as u16, mask.width(), &mut self.runs);
            let this_row = first..self.runs.len();
            self.parent.extend(this_row.clone().map(|i| i as u32));
            self.join_rows(prev_row, this_row.clone());
            prev_row = this_row;
        }
        self.collect();
        &self.blobs
    }

    /// The runs of the last labelling, each with its component's root.
    pub fn runs(&self) -> &[Run] {
        &self.runs
    }

    fn find(&mut self, mut i: u32) -> u32 {
        while self.parent[i as usize] != i {
            let p = self.parent[i as usize];
            // Path halving.
            self.parent[i as usize] = self.parent[p as usize];
            i = p;
        }
        i
    }

    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        // The smaller index is the root: the component's first run in raster order.
        if ra < rb {
            self.parent[rb as usize] = ra;
        } else if rb < ra {
            self.parent[ra as usize] = rb;
        }
    }

    /// Join runs of the row below to the runs above they touch, corners included.
    fn join_rows(&mut self, above: std::ops::Range<usize>, below: std::ops::Range<usize>) {
        let (mut i, mut j) = (above.start, below.start);
        while i < above.end && j < below.end {
            let (a, b) = (self.runs[i], self.runs[j]);
            // 8-connected: overlap once each is widened by one column.
            if u32::from(a.start) <= u32::from(b.end) + 1
                && u32::from(b.start) <= u32::from(a.end) + 1
            {
                self.union(i as u32, j as u32);
            }
            if a.end < b.end {
                i += 1;
            } else {
                j += 1;
            }
        }
    }

    fn collect(&mut self) {
        self.blob_of_root.clear();
        self.blob_of_root.resize(self.runs.len(), u32::MAX);
        for i in 0..self.runs.len() {
            let root = self.find(i as u32);
            let run = self.runs[i];
            self.runs[i].label = root;
            let idx = match self.blob_of_root[root as usize] {
                u32::MAX => {
                    self.blob_of_root[root as usize] = self.blobs.len() as u32;
                    self.blobs.push(Blob {
                        root,
                        area: 0,
                        sum_2x: 0,
                        sum_2y: 0,
                        bbox: (run.start, run.row, run.end, run.row),
                    });
                    self.blobs.len() - 1
                }
                k => k as usize,
            };
            let blob = &mut self.blobs[idx];
            let n = u64::from(run.end - run.start) + 1;
            blob.area += n as u32;
            // Σ (2c + 1) for c in start ..= end = n·(start + end + 1).
            blob.sum_2x += n * (u64::from(run.start) + u64::from(run.end) + 1);
            blob.sum_2y += n * (2 * u64::from(run.row) + 1);
            let (x0, y0, x1, y1) = &mut blob.bbox;
            *x0 = (*x0).min(run.start);
            *x1 = (*x1).max(run.end);
            *y0 = (*y0).min(run.row);
            *y1 = (*y1).max(run.row);
        }
    }
}

/// Append the runs of one packed row. A run starts at a set bit whose left neighbour
/// is clear and ends at a set bit whose right neighbour is clear; the k-th end closes
/// the k-th start.
fn push_runs(words: &[u64], row: u16, width: usize, runs: &mut Vec<Run>) {
    let first = runs.len();
    let mut closed = first;
    for (i, &x) in words.iter().enumerate() {
        let before = if i == 0 { 0 } else { words[i - 1] };
        let after = words.get(i + 1).copied().unwrap_or(0);
        let mut starts = x & !((x << 1) | (before >> 63));
        let mut ends = x & !((x >> 1) | (after << 63));
        let base = (i * 64) as u16;
        while starts != 0 {
            let c = base + starts.trailing_zeros() as u16;
            runs.push(Run {
                row,
                start: c,
                end: c,
                label: 0,
            });
            starts &= starts - 1;
        }
        while ends != 0 {
            runs[closed].end = base + ends.trailing_zeros() as u16;
            closed += 1;
            ends &= ends - 1;
        }
    }
    debug_assert_eq!(closed, runs.len(), "every run ends within the row");
    debug_assert!(runs[first..].iter().all(|r| usize::from(r.end) < width));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask_of(rows: &[&str]) -> BitMask {
        let (w, h) = (rows[0].len(), rows.len());
        let bytes: Vec<u8> = rows
            .iter()
            .flat_map(|r| r.bytes().map(|b| if b == b'#' { 255 } else { 0 }))
            .collect();
        let mut m = BitMask::default();
        m.pack_from(&bytes, w, h);
        m
    }

    #[test]
    fn diagonal_neighbours_join_and_separate_shapes_do_not() {
        let m = mask_of(&[
            "##....#.", //
            "..#...#.", //
            "...#....", //
            "......##", //
        ]);
        let mut l = Labeller::default();
        let blobs = l.label(&m);
        let areas: Vec<u32> = blobs.iter().map(|b| b.area).collect();
        assert_eq!(areas, vec![4, 2, 2]);
        assert_eq!(blobs[0].bbox, (0, 0, 3, 2));
        assert_eq!(blobs[2].bbox, (6, 3, 7, 3));
    }

    #[test]
    fn a_u_shape_is_one_blob_and_runs_cross_word_boundaries() {
        let mut rows = vec![String::new(); 3];
        for (r, row) in rows.iter_mut().enumerate() {
            for c in 0..200 {
                let set = (r < 2 && (c == 10 || c == 150)) || (r == 2 && (10..=150).contains(&c));
                row.push(if set { '#' } else { '.' });
            }
        }
        let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
        let m = mask_of(&refs);
        let mut l = Labeller::default();
        let blobs = l.label(&m).to_vec();
        assert_eq!(blobs.len(), 1);
        assert_eq!(blobs[0].area, 4 + 141);
        assert_eq!(blobs[0].bbox, (10, 0, 150, 2));
        let (cx, _) = blobs[0].centroid();
        assert!((cx - 80.5).abs() < 1e-9, "{cx}");
    }
}
