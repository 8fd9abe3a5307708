//! The Butterworth design and the zero-phase run against scipy 1.17.1
//! (`signal.butter`, `signal.sosfiltfilt`), whose outputs were computed once
//! and committed: `tests/fixtures/log/filter_oracle.json`, written by
//! `make_filter_oracle.py` beside it.

use armcheck::log::filter::Butterworth;

fn oracle() -> serde_json::Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/log/filter_oracle.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The cascade's transfer function as one numerator and denominator.
fn polynomials(f: &Butterworth) -> (Vec<f64>, Vec<f64>) {
    let mul = |p: &[f64], q: &[f64]| {
        let mut r = vec![0.0; p.len() + q.len() - 1];
        for (i, a) in p.iter().enumerate() {
            for (j, b) in q.iter().enumerate() {
                r[i + j] += a * b;
            }
        }
        r
    };
    let (mut b, mut a) = (vec![1.0], vec![1.0]);
    for s in &f.sections {
        let (nb, na) = if s.b[2] == 0.0 && s.a[1] == 0.0 {
            (vec![s.b[0], s.b[1]], vec![1.0, s.a[0]])
        } else {
            (s.b.to_vec(), vec![1.0, s.a[0], s.a[1]])
        };
        b = mul(&b, &nb);
        a = mul(&a, &na);
    }
    (b, a)
}

#[test]
fn design_and_zero_phase_run_match_scipy() {
    let oracle = oracle();
    let fs = oracle["fs"].as_f64().unwrap();
    let x = numbers(&oracle["x"]);
    for case in oracle["cases"].as_array().unwrap() {
        let order = case["order"].as_u64().unwrap() as usize;
        let cutoff = case["cutoff_hz"].as_f64().unwrap();
        let f = Butterworth::low_pass(order, cutoff, fs).unwrap();
        let (b, a) = polynomials(&f);
        // Coefficients of order ≤ 6 are sums of a few products of O(1) terms:
        // rounding is below 1e-13 of the largest (scipy's butter via zpk2tf).
        for (ours, theirs) in b
            .iter()
            .zip(numbers(&case["b"]))
            .chain(a.iter().zip(numbers(&case["a"])))
        {
            assert!(
                (ours - theirs).abs() < 1e-12,
                "order {order} at {cutoff} Hz: {ours} vs {theirs}"
            );
        }
        let y = f.filtfilt(&x).unwrap();
        let expected = numbers(&case["y"]);
        assert_eq!(y.len(), expected.len());
        // Same padding, same initial states; the cascades differ only in
        // how the gain is split between sections: rounding, ~1e-14 of |x| ≤ 2.
        for (k, (ours, theirs)) in y.iter().zip(&expected).enumerate() {
            assert!(
                (ours - theirs).abs() < 1e-10,
                "order {order} at {cutoff} Hz, sample {k}: {ours} vs {theirs}"
            );
        }
    }
}

#[test]
fn the_padding_needs_more_samples_than_it_adds() {
    let f = Butterworth::low_pass(4, 10.0, 1000.0).unwrap();
    assert_eq!(f.pad_len(), 15); // scipy: 3 × (2 × 2 sections + 1)
    assert!(f.filtfilt(&[0.0; 15]).is_none());
    assert_eq!(f.filtfilt(&[1.0; 16]).unwrap().len(), 16);
    let odd = Butterworth::low_pass(3, 10.0, 1000.0).unwrap();
    assert_eq!(odd.pad_len(), 12); // one first-order section: one tap less
}
