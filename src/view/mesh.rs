//! Meshes as the page carries them: decimated by vertex clustering to at
//! most [`TRIANGLE_BUDGET`] triangles, then vertices and indices as base64
//! little-endian float32 and uint32.

use serde::Serialize;

/// Most triangles one mesh keeps in a page. A UR5's seven visual meshes at
/// this budget make a page of about 1.5 MB (the test of the UR5 page bounds
/// it by 3 MB).
pub const TRIANGLE_BUDGET: usize = 6_000;

/// One mesh in the page: vertices (m, in the mesh frame, scale applied) and
/// triangles, each as base64.
#[derive(Debug, Clone, Serialize)]
pub struct PageMesh {
    /// The file it was read from.
    pub file: String,
    /// Triangles in the file.
    pub triangles_read: usize,
    /// Triangles kept (≤ [`TRIANGLE_BUDGET`]).
    pub triangles: usize,
    /// Vertices: base64 of x, y, z float32 each, little-endian.
    pub vertices: String,
    /// Triangles: base64 of three uint32 indices each, little-endian.
    pub indices: String,
}

impl PageMesh {
    /// The mesh of `points` and `triangles`, decimated to `budget` triangles.
    pub fn new(file: String, points: &[[f64; 3]], triangles: &[[u32; 3]], budget: usize) -> Self {
        let (kept_points, kept) = decimate(points, triangles, budget);
        let mut v = Vec::with_capacity(kept_points.len() * 12);
        for p in &kept_points {
            for c in p {
                // f32 is the page's precision (WebGL draws in f32).
                v.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        let mut i = Vec::with_capacity(kept.len() * 12);
        for t in &kept {
            for k in t {
                i.extend_from_slice(&k.to_le_bytes());
            }
        }
        PageMesh {
            file,
            triangles_read: triangles.len(),
            triangles: kept.len(),
            vertices: base64(&v),
            indices: base64(&i),
        }
    }
}

/// The vertex-clustered mesh with at most `budget` triangles: vertices
/// snapped to the finest grid (cells per longest side, found by bisection)
/// at which the surviving distinct triangles fit, each cell's vertices
/// merged at their mean. A mesh within the budget is returned unchanged.
pub fn decimate(
    points: &[[f64; 3]],
    triangles: &[[u32; 3]],
    budget: usize,
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    if triangles.len() <= budget || points.is_empty() {
        return (points.to_vec(), triangles.to_vec());
    }
    let (mut lo, mut hi) = (1usize, 4096usize);
    let mut best = cluster(points, triangles, lo);
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        let candidate = cluster(points, triangles, mid);
        if candidate.1.len() <= budget {
            best = candidate;
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    best
}

/// Vertices merged on a grid of `cells` per longest bounding-box side;
/// collapsed and repeated triangles dropped.
fn cluster(
    points: &[[f64; 3]],
    triangles: &[[u32; 3]],
    cells: usize,
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    use std::collections::{HashMap, HashSet};
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    let side = (0..3).map(|k| max[k] - min[k]).fold(0.0, f64::max);
    let cell = if side > 0.0 { side / cells as f64 } else { 1.0 };
    let mut index: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sums: Vec<([f64; 3], f64)> = Vec::new();
    let map: Vec<u32> = points
        .iter()
        .map(|p| {
            let key = [0, 1, 2].map(|k| ((p[k] - min[k]) / cell).floor() as i64);
            let next = u32::try_from(sums.len()).unwrap_or(u32::MAX);
            let id = *index.entry(key).or_insert_with(|| {
                sums.push(([0.0; 3], 0.0));
                next
            });
            let s = &mut sums[id as usize];
            for (sum, c) in s.0.iter_mut().zip(p) {
                *sum += c;
            }
            s.1 += 1.0;
            id
        })
        .collect();
    let merged = sums.iter().map(|(s, n)| s.map(|c| c / n)).collect();
    let mut seen = HashSet::new();
    let kept = triangles
        .iter()
        .filter_map(|t| {
            let m = t.map(|i| map.get(i as usize).copied().unwrap_or(0));
            let distinct = m[0] != m[1] && m[1] != m[2] && m[0] != m[2];
            let mut key = m;
            key.sort_unstable();
            (distinct && seen.insert(key)).then_some(m)
        })
        .collect();
    (merged, kept)
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [0, 1, 2].map(|k| chunk.get(k).copied().unwrap_or(0));
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        // RFC 4648 §10.
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
    }

    /// A UV sphere of `n` × `2n` quads, two triangles each.
    fn sphere(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for i in 0..=n {
            let th = std::f64::consts::PI * i as f64 / n as f64;
            for j in 0..2 * n {
                let ph = std::f64::consts::PI * j as f64 / n as f64;
                p.push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
            }
        }
        let at = |i: usize, j: usize| (i * 2 * n + j % (2 * n)) as u32;
        let mut t = Vec::new();
        for i in 0..n {
            for j in 0..2 * n {
                t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        (p, t)
    }

    #[test]
    fn decimation_meets_the_budget_and_keeps_the_shape() {
        let (p, t) = sphere(80);
        assert!(t.len() > 20_000);
        let (q, kept) = decimate(&p, &t, 2_000);
        assert!(kept.len() <= 2_000 && kept.len() > 500, "{}", kept.len());
        // Every merged vertex is a mean of points of the unit sphere within
        // one grid cell (side 2 / cells, cells ≥ 16 here): within 0.1 of it.
        for v in &q {
            let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!((r - 1.0).abs() < 0.1, "{r}");
        }
        // Within the budget: unchanged.
        let (same_p, same_t) = decimate(&p, &t, t.len());
        assert_eq!((same_p.len(), same_t.len()), (p.len(), t.len()));
    }
}
