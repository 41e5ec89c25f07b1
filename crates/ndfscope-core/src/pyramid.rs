//! The one linear reduction operator R_k (MATH.md, "Frame, decoding, footprints").
//!
//! Level k is `max(1, floor(W / 2^k))` by `max(1, floor(H / 2^k))` texels. One step maps
//! level k-1 to level k per axis with an area-weighted box: parent i covers
//! `[i s, (i+1) s)` of the level below, `s = W_(k-1) / W_k`, and each child is weighted by
//! its overlap divided by `s` (the plain 2x2 box when the size halves exactly). The step is
//! separable, so R_k (k steps) is too: its footprint of a level-k texel over level 0 is the
//! outer product of two per-axis weight lists, [`Footprints`].
//!
//! Every linear quantity (moments, SH coefficients, colours, shaded values) goes through
//! the same steps, so every method is compared with the ground truth under the same
//! footprint weights.

use crate::planes::Planes;
use rayon::prelude::*;

/// One tap of a sampling kernel: level k, texel (x, y) of that level, weight.
pub type Tap = (usize, usize, usize, f32);

/// Asks the system to back the buffer of `v` (its whole capacity) with huge pages
/// where it can (Linux: `madvise(MADV_HUGEPAGE)` on the 2 MiB-aligned part, when the
/// system leaves huge pages to the program's advice). A large fresh buffer is otherwise
/// made of 4 KiB pages, each mapped on its first write; for the tens of MiB a map or a
/// level holds, that mapping costs more than writing the values. Call it before the
/// buffer is first written. Only advice: the contents and the results are the same
/// either way, and anywhere else it does nothing.
pub fn advise_huge_pages<T>(v: &Vec<T>) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        const MADV_HUGEPAGE: std::ffi::c_int = 14;
        unsafe extern "C" {
            fn madvise(
                addr: *mut std::ffi::c_void,
                len: usize,
                advice: std::ffi::c_int,
            ) -> std::ffi::c_int;
        }
        let start = v.as_ptr() as usize;
        let end = start + v.capacity() * std::mem::size_of::<T>();
        let (a, b) = (start.next_multiple_of(HUGE), end & !(HUGE - 1));
        if b > a {
            // SAFETY: the range lies inside the vector's own allocation and is page
            // aligned; MADV_HUGEPAGE changes how the pages are backed, never what they
            // hold, and a refusal (an error return) is ignored.
            unsafe {
                madvise(a as *mut std::ffi::c_void, b - a, MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = v;
}

/// A zeroed level of `channels` channels, its buffer advised to huge pages.
fn new_level(w: usize, h: usize, channels: usize) -> Planes {
    let p = Planes::new(w, h, channels);
    advise_huge_pages(&p.data);
    p
}

/// Size of level `k` of a `width` x `height` map (the GPU rule).
pub fn level_size(width: usize, height: usize, k: usize) -> (usize, usize) {
    let f = |n: usize| {
        if k >= usize::BITS as usize {
            1
        } else {
            (n >> k).max(1)
        }
    };
    (f(width), f(height))
}

/// Number of levels, level 0 included, down to 1x1.
pub fn level_count(width: usize, height: usize) -> usize {
    let m = width.max(height).max(1);
    (usize::BITS - m.leading_zeros()) as usize
}

/// Per-axis weights of one step or of a composite of steps, in compressed rows:
/// parent `i` has taps `idx[start[i]..start[i+1]]` with weights `w[..]` (summing to 1).
#[derive(Clone, Debug)]
pub struct AxisTaps {
    pub start: Vec<u32>,
    pub idx: Vec<u32>,
    pub w: Vec<f32>,
}

impl AxisTaps {
    /// One area-weighted box step from `n_child` texels to `n_parent` texels.
    pub fn step(n_child: usize, n_parent: usize) -> Self {
        assert!(n_parent >= 1 && n_parent <= n_child);
        let s = n_child as f64 / n_parent as f64;
        let mut t = AxisTaps {
            start: vec![0],
            idx: Vec::new(),
            w: Vec::new(),
        };
        for i in 0..n_parent {
            let a = i as f64 * s;
            let b = (i + 1) as f64 * s;
            let c0 = a.floor() as usize;
            let c1 = (b.ceil() as usize).min(n_child);
            for c in c0..c1 {
                let overlap = (b.min(c as f64 + 1.0) - a.max(c as f64)).max(0.0);
                if overlap > 1e-12 {
                    t.idx.push(c as u32);
                    t.w.push((overlap / s) as f32);
                }
            }
            t.start.push(t.idx.len() as u32);
        }
        t
    }

    /// The taps of one step followed by `next` (child -> parent -> grandparent).
    ///
    /// A grandparent's children form one run of indices (each parent's taps are a run,
    /// and consecutive parents' runs meet or overlap), so they are summed in f64 in a
    /// dense window over that run, in the order the products come.
    pub fn then(&self, next: &AxisTaps) -> AxisTaps {
        let mut t = AxisTaps {
            start: vec![0],
            idx: Vec::new(),
            w: Vec::new(),
        };
        let mut acc: Vec<(bool, f64)> = Vec::new();
        for g in 0..next.len() {
            let (lo, hi) = next.taps(g).fold((u32::MAX, 0), |(lo, hi), (p, _)| {
                let r = self.start[p as usize] as usize..self.start[p as usize + 1] as usize;
                let run = &self.idx[r];
                match (run.first(), run.last()) {
                    (Some(&a), Some(&b)) => (lo.min(a), hi.max(b + 1)),
                    _ => (lo, hi),
                }
            });
            acc.clear();
            acc.resize(hi.saturating_sub(lo) as usize, (false, 0.0));
            for (p, wp) in next.taps(g) {
                for (c, wc) in self.taps(p as usize) {
                    let e = &mut acc[(c - lo) as usize];
                    *e = (true, e.1 + wp as f64 * wc as f64);
                }
            }
            for (i, &(used, w)) in acc.iter().enumerate() {
                if used {
                    t.idx.push(lo + i as u32);
                    t.w.push(w as f32);
                }
            }
            t.start.push(t.idx.len() as u32);
        }
        t
    }

    /// The identity on `n` texels (level 0's footprint of itself).
    pub fn identity(n: usize) -> Self {
        AxisTaps {
            start: (0..=n as u32).collect(),
            idx: (0..n as u32).collect(),
            w: vec![1.0; n],
        }
    }

    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    #[inline]
    pub fn taps(&self, i: usize) -> impl Iterator<Item = (u32, f32)> + '_ {
        let r = self.start[i] as usize..self.start[i + 1] as usize;
        self.idx[r.clone()]
            .iter()
            .copied()
            .zip(self.w[r].iter().copied())
    }
}

/// One reduction step from a `cw` x `ch` level to a `pw` x `ph` level of `channels`
/// channels, reading child texels through `fetch(x, y, out)`. With `fetch` copying a
/// stored level this is the plain step; with `fetch` encoding a normal, it fuses the
/// encoding of level 0 into the first step so level 0 is never stored.
///
/// Each parent sums `wx * wy * child` over its taps, rows of taps outer and columns
/// inner, in f32 from 0; the common channel counts have their own loop with the count
/// fixed at compile time (the same sums in the same order, so the same bits).
pub fn reduce_with(
    (cw, ch): (usize, usize),
    (pw, ph): (usize, usize),
    channels: usize,
    fetch: impl Fn(usize, usize, &mut [f32]) + Sync,
) -> Planes {
    let tx = AxisTaps::step(cw, pw);
    let ty = AxisTaps::step(ch, ph);
    let mut out = new_level(pw, ph, channels);
    let d = &mut out.data;
    match channels {
        0 => {}
        3 => step_rows::<3>(&tx, &ty, d, &fetch),
        4 => step_rows::<4>(&tx, &ty, d, &fetch),
        5 => step_rows::<5>(&tx, &ty, d, &fetch),
        6 => step_rows::<6>(&tx, &ty, d, &fetch),
        9 => step_rows::<9>(&tx, &ty, d, &fetch),
        10 => step_rows::<10>(&tx, &ty, d, &fetch),
        c => step_rows_any(c, &tx, &ty, d, &fetch),
    }
    out
}

/// [`reduce_with`]'s step for `C` channels: parallel by parent rows, each parent summed
/// in registers and written once (a fresh level's pages are first touched by a write).
fn step_rows<const C: usize>(
    tx: &AxisTaps,
    ty: &AxisTaps,
    out: &mut [f32],
    fetch: &(impl Fn(usize, usize, &mut [f32]) + Sync),
) {
    out.par_chunks_mut(tx.len() * C)
        .enumerate()
        .for_each(|(y, row)| {
            let mut tmp = [0.0f32; C];
            let rows = ty.start[y] as usize..ty.start[y + 1] as usize;
            let (ys, wys) = (&ty.idx[rows.clone()], &ty.w[rows]);
            for (x, dst) in row.chunks_exact_mut(C).enumerate() {
                let cols = tx.start[x] as usize..tx.start[x + 1] as usize;
                let (xs, wxs) = (&tx.idx[cols.clone()], &tx.w[cols]);
                let mut acc = [0.0f32; C];
                for (&cy, &wy) in ys.iter().zip(wys) {
                    for (&cx, &wx) in xs.iter().zip(wxs) {
                        fetch(cx as usize, cy as usize, &mut tmp);
                        let w = wx * wy;
                        for (a, s) in acc.iter_mut().zip(&tmp) {
                            *a += w * s;
                        }
                    }
                }
                dst.copy_from_slice(&acc);
            }
        });
}

/// [`step_rows`] for any channel count.
fn step_rows_any(
    c: usize,
    tx: &AxisTaps,
    ty: &AxisTaps,
    out: &mut [f32],
    fetch: &(impl Fn(usize, usize, &mut [f32]) + Sync),
) {
    out.par_chunks_mut(tx.len() * c).enumerate().for_each_init(
        || (vec![0.0f32; c], vec![0.0f32; c]),
        |(tmp, acc), (y, row)| {
            for (x, dst) in row.chunks_exact_mut(c).enumerate() {
                acc.fill(0.0);
                for (cy, wy) in ty.taps(y) {
                    for (cx, wx) in tx.taps(x) {
                        fetch(cx as usize, cy as usize, tmp);
                        let w = wx * wy;
                        for (a, s) in acc.iter_mut().zip(tmp.iter()) {
                            *a += w * s;
                        }
                    }
                }
                dst.copy_from_slice(acc);
            }
        },
    );
}

/// One step of a stored level.
pub fn reduce(src: &Planes) -> Planes {
    let (w, h) = next_size(src.width, src.height);
    reduce_with(
        (src.width, src.height),
        (w, h),
        src.channels,
        |x, y, out| out.copy_from_slice(src.texel(x, y)),
    )
}

/// Size of the level below a `w` x `h` level.
pub fn next_size(w: usize, h: usize) -> (usize, usize) {
    ((w / 2).max(1), (h / 2).max(1))
}

/// Level k of a quantity whose level-0 texel (x, y) of a `size` map `fetch` writes
/// (`channels` floats): level 0 made whole when k = 0, else never stored (the first
/// step reads it on the fly), then k - 1 steps.
pub fn level_of(
    size: (usize, usize),
    k: usize,
    channels: usize,
    fetch: impl Fn(usize, usize, &mut [f32]) + Sync,
) -> Planes {
    let (w, h) = size;
    if k == 0 {
        return Planes::from_fn(w, h, channels, fetch);
    }
    let mut img = reduce_with((w, h), next_size(w, h), channels, fetch);
    for _ in 1..k {
        img = reduce(&img);
    }
    img
}

/// The whole pyramid of a stored level 0, level 0 included.
pub fn pyramid(level0: Planes) -> Vec<Planes> {
    let n = level_count(level0.width, level0.height);
    let mut levels = vec![level0];
    for _ in 1..n {
        let next = reduce(levels.last().unwrap());
        levels.push(next);
    }
    levels
}

/// Levels 1..=max_level (at most to 1x1) of a pyramid whose level 0 is given implicitly
/// by `fetch0` (never stored). `progress(f)` is called with the fraction done, in [0, 1].
pub fn build_implicit(
    (w, h): (usize, usize),
    channels: usize,
    max_level: usize,
    fetch0: impl Fn(usize, usize, &mut [f32]) + Sync,
    progress: &(dyn Fn(f32) + Sync),
) -> Vec<Planes> {
    let n = level_count(w, h).min(max_level.saturating_add(1));
    let mut levels: Vec<Planes> = Vec::with_capacity(n.saturating_sub(1));
    if n <= 1 {
        progress(1.0);
        return levels;
    }
    let total: f64 = (1..n)
        .map(|k| {
            let (a, b) = level_size(w, h, k - 1);
            (a * b) as f64
        })
        .sum();
    let mut done = 0.0;
    let first = reduce_with((w, h), next_size(w, h), channels, fetch0);
    done += (w * h) as f64;
    progress((done / total) as f32);
    levels.push(first);
    for _ in 2..n {
        let prev = levels.last().unwrap();
        done += prev.len_texels() as f64;
        let next = reduce(prev);
        levels.push(next);
        progress((done / total) as f32);
    }
    levels
}

/// Fewest rows a level built straight from level 0 has: that build runs in parallel by
/// rows, so a level with fewer rows is reached by steps from the lowest level above it
/// that has this many (a constant, so the result does not depend on the machine).
pub const DIRECT_MIN_ROWS: usize = 64;

/// Level `k` (>= 1) of the pyramid of a level 0 given implicitly by `fetch0`, straight
/// from level 0 with the composite footprints of R_k: nothing but level k is stored
/// (and, per thread, one fetched level-0 row and one row of f64 sums).
///
/// Parallel by rows of level k. Each level-0 row under a level-k row is fetched whole
/// once for that row, reduced across x with the composite x taps and added with its y
/// weight, in f64, and the sum is rounded to f32 once. It equals k [`reduce`] steps up to
/// their f32 rounding (each step rounds; the weights are the same f32 step weights
/// composed in f64). A level-0 row under two level-k rows (sizes that do not halve
/// exactly) is fetched for both.
pub fn level_direct(
    fp: &Footprints,
    k: usize,
    channels: usize,
    fetch0: impl Fn(usize, usize, &mut [f32]) + Sync,
    progress: &(dyn Fn(f32) + Sync),
) -> Planes {
    assert!(
        k >= 1 && k < fp.levels(),
        "level {k} of a {}x{} map: it has levels 0..{}",
        fp.width,
        fp.height,
        fp.levels()
    );
    let (w0, c) = (fp.width, channels);
    let (pw, ph) = level_size(fp.width, fp.height, k);
    let (tx, ty) = (&fp.x[k], &fp.y[k]);
    let mut out = new_level(pw, ph, c);
    if c == 0 {
        progress(1.0);
        return out;
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    out.data.par_chunks_mut(pw * c).enumerate().for_each_init(
        || (vec![0.0f32; w0 * c], vec![0.0f64; pw * c]),
        |(row0, acc), (j, dst)| {
            acc.fill(0.0);
            for (y0, wy) in ty.taps(j) {
                for (x0, t) in row0.chunks_exact_mut(c).enumerate() {
                    fetch0(x0, y0 as usize, t);
                }
                for (i, a) in acc.chunks_exact_mut(c).enumerate() {
                    for (x0, wx) in tx.taps(i) {
                        let wt = wy as f64 * wx as f64;
                        let src = &row0[x0 as usize * c..(x0 as usize + 1) * c];
                        for (s, v) in a.iter_mut().zip(src) {
                            *s += wt * *v as f64;
                        }
                    }
                }
            }
            for (d, s) in dst.iter_mut().zip(acc.iter()) {
                *d = *s as f32;
            }
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if n * 100 / ph != (n - 1) * 100 / ph {
                progress(n as f32 / ph as f32);
            }
        },
    );
    out
}

/// Levels `levels` (clamped to 1..=the top level) of the pyramid of a level 0 given
/// implicitly by `fetch0`, and nothing below them: the first is built straight from
/// level 0 ([`level_direct`], or by steps from the lowest level above it with
/// [`DIRECT_MIN_ROWS`] rows, or from level 1 when even that one has fewer), the others by
/// steps from it. Starting at level 1 this is [`build_implicit`], bit for bit.
pub fn build_range(
    fp: &Footprints,
    channels: usize,
    levels: std::ops::RangeInclusive<usize>,
    fetch0: impl Fn(usize, usize, &mut [f32]) + Sync,
    progress: &(dyn Fn(f32) + Sync),
) -> Vec<Planes> {
    let (w, h) = (fp.width, fp.height);
    let (lo, hi) = clamp_range(w, h, levels);
    if lo > hi {
        progress(1.0);
        return Vec::new();
    }
    if lo == 1 {
        return build_implicit((w, h), channels, hi, fetch0, progress);
    }
    let base = (1..=lo)
        .rev()
        .find(|&m| level_size(w, h, m).1 >= DIRECT_MIN_ROWS)
        .unwrap_or(1);
    let mut first = if base == 1 {
        reduce_with((w, h), next_size(w, h), channels, fetch0)
    } else {
        level_direct(fp, base, channels, fetch0, &|f| progress(0.99 * f))
    };
    for _ in base..lo {
        first = reduce(&first);
    }
    let mut out = vec![first];
    for _ in lo..hi {
        let next = reduce(out.last().unwrap());
        out.push(next);
    }
    progress(1.0);
    out
}

/// The stored levels a bake of `levels` holds on a `w` x `h` map: (first, last), from 1
/// to the top level; first > last when there are none.
pub fn clamp_range(w: usize, h: usize, levels: std::ops::RangeInclusive<usize>) -> (usize, usize) {
    let top = level_count(w, h) - 1;
    ((*levels.start()).max(1), (*levels.end()).min(top))
}

/// The composite footprints of R_k over level 0, per axis, for every level.
#[derive(Clone, Debug)]
pub struct Footprints {
    pub width: usize,
    pub height: usize,
    /// `x[k]`, `y[k]`: taps from level-k texels to level-0 columns / rows.
    pub x: Vec<AxisTaps>,
    pub y: Vec<AxisTaps>,
}

impl Footprints {
    pub fn new(width: usize, height: usize) -> Self {
        let n = level_count(width, height);
        let mut x = vec![AxisTaps::identity(width)];
        let mut y = vec![AxisTaps::identity(height)];
        for k in 1..n {
            let (pw, ph) = level_size(width, height, k - 1);
            let (cw, chh) = level_size(width, height, k);
            let sx = AxisTaps::step(pw, cw);
            let sy = AxisTaps::step(ph, chh);
            let nx = x[k - 1].then(&sx);
            let ny = y[k - 1].then(&sy);
            x.push(nx);
            y.push(ny);
        }
        Footprints {
            width,
            height,
            x,
            y,
        }
    }

    pub fn levels(&self) -> usize {
        self.x.len()
    }

    /// Every level-0 texel under level-k texel (i, j), with its weight (the weights sum to 1).
    pub fn texels(
        &self,
        k: usize,
        i: usize,
        j: usize,
    ) -> impl Iterator<Item = (usize, usize, f32)> + '_ {
        let ty = &self.y[k];
        let tx = &self.x[k];
        ty.taps(j).flat_map(move |(y0, wy)| {
            tx.taps(i)
                .map(move |(x0, wx)| (x0 as usize, y0 as usize, wx * wy))
        })
    }

    /// Number of level-0 texels under level-k texel (i, j).
    pub fn count(&self, k: usize, i: usize, j: usize) -> usize {
        let c = |t: &AxisTaps, i: usize| (t.start[i + 1] - t.start[i]) as usize;
        c(&self.x[k], i) * c(&self.y[k], j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The step as first written: each parent's taps summed into the zeroed level,
    /// one fetched texel at a time.
    fn reduce_reference(
        (cw, ch): (usize, usize),
        (pw, ph): (usize, usize),
        c: usize,
        fetch: impl Fn(usize, usize, &mut [f32]),
    ) -> Planes {
        let tx = AxisTaps::step(cw, pw);
        let ty = AxisTaps::step(ch, ph);
        let mut out = Planes::new(pw, ph, c);
        let mut tmp = vec![0.0f32; c];
        for y in 0..ph {
            for x in 0..pw {
                for (cy, wy) in ty.taps(y) {
                    for (cx, wx) in tx.taps(x) {
                        fetch(cx as usize, cy as usize, &mut tmp);
                        let w = wx * wy;
                        for (d, s) in out.texel_mut(x, y).iter_mut().zip(&tmp) {
                            *d += w * s;
                        }
                    }
                }
            }
        }
        out
    }

    /// The composite taps as first written: a list searched for each child.
    fn then_reference(a: &AxisTaps, next: &AxisTaps) -> AxisTaps {
        let mut t = AxisTaps {
            start: vec![0],
            idx: Vec::new(),
            w: Vec::new(),
        };
        let mut acc: Vec<(u32, f64)> = Vec::new();
        for g in 0..next.len() {
            acc.clear();
            for (p, wp) in next.taps(g) {
                for (c, wc) in a.taps(p as usize) {
                    match acc.iter_mut().find(|(i, _)| *i == c) {
                        Some(e) => e.1 += wp as f64 * wc as f64,
                        None => acc.push((c, wp as f64 * wc as f64)),
                    }
                }
            }
            acc.sort_by_key(|e| e.0);
            for &(c, w) in &acc {
                t.idx.push(c);
                t.w.push(w as f32);
            }
            t.start.push(t.idx.len() as u32);
        }
        t
    }

    /// Values of every sign and size, -0.0 and subnormals among them.
    fn value(x: usize, y: usize, k: usize) -> f32 {
        let h =
            (x as u32).wrapping_mul(2654435761) ^ (y as u32).wrapping_mul(40503) ^ (k as u32 * 97);
        match h % 11 {
            0 => -0.0,
            1 => f32::MIN_POSITIVE / 3.0,
            2 => -1e30,
            _ => (h as f32 / u32::MAX as f32 - 0.5) * 3.0,
        }
    }

    #[test]
    fn the_step_is_bit_for_bit_the_reference() {
        for (cw, ch) in [(8, 8), (7, 5), (16, 3), (1, 9), (745, 4), (33, 17)] {
            let (pw, ph) = next_size(cw, ch);
            for c in [1, 2, 3, 4, 5, 6, 7, 9, 10, 16, 64] {
                let fetch = |x: usize, y: usize, o: &mut [f32]| {
                    for (k, v) in o.iter_mut().enumerate() {
                        *v = value(x, y, k);
                    }
                };
                let a = reduce_with((cw, ch), (pw, ph), c, fetch);
                let b = reduce_reference((cw, ch), (pw, ph), c, fetch);
                let bits = |p: &Planes| p.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "{cw}x{ch}, {c} channels");
            }
        }
    }

    #[test]
    fn huge_page_advice_leaves_any_buffer_as_it_is() {
        // Empty, zero-sized, smaller than a huge page, and one spanning several.
        advise_huge_pages(&Vec::<f32>::new());
        advise_huge_pages(&vec![(); 1000]);
        for n in [1usize, 1000, 3 << 20] {
            let mut v: Vec<u32> = Vec::with_capacity(n);
            advise_huge_pages(&v);
            v.extend(0..n as u32);
            assert!(v.iter().enumerate().all(|(i, &x)| x == i as u32));
            let p = new_level(n.min(4096), 3, 5);
            assert!(p.data.iter().all(|&x| x == 0.0) && p.data.len() == n.min(4096) * 15);
        }
    }

    #[test]
    fn composite_taps_are_bit_for_bit_the_reference() {
        for n in [1usize, 2, 3, 5, 8, 745, 1000, 2048] {
            let mut a = AxisTaps::identity(n);
            let mut b = AxisTaps::identity(n);
            let mut m = n;
            while m > 1 {
                let step = AxisTaps::step(m, m / 2);
                a = a.then(&step);
                b = then_reference(&b, &step);
                assert_eq!(a.start, b.start, "{n} -> {}", m / 2);
                assert_eq!(a.idx, b.idx, "{n} -> {}", m / 2);
                let bits = |t: &AxisTaps| t.w.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "{n} -> {}", m / 2);
                m /= 2;
            }
        }
    }
}
