//! The plant's state: serialization round trips that continue bit for bit, refusal of
//! foreign, truncated and invalid states, and reset.

mod common;

use common::{all_models, block_inputs, out_bits, plant};
use fmi2::persist::{Persist, StateReader, StateWriter};
use quadrotor_plant::physics::{PayloadModel, PlantParams, WindModel};

/// Runs 1.2 s, saves, continues 1 s; a fresh plant loaded from the saved state must repeat
/// those outputs bit for bit, and every truncation of the state must be refused.
fn persist_round_trip(p: PlantParams) {
    let mut a = plant(p.clone());
    for n in 0..120 {
        a.step(&block_inputs(&p, n), 1e-2).unwrap();
    }
    let mut w = StateWriter::new();
    a.save(&mut w);
    let bytes = w.into_bytes();
    let mut expected = Vec::new();
    for n in 120..220 {
        a.step(&block_inputs(&p, n), 1e-2).unwrap();
        expected.push(out_bits(&a.outputs()));
    }
    // A fresh plant with other parameters: loading replaces everything.
    let mut b = plant(PlantParams::default());
    let mut r = StateReader::new(&bytes);
    b.load(&mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(*b.params(), p);
    assert!((b.time() - 1.2).abs() < 1e-12);
    for (i, n) in (120..220).enumerate() {
        b.step(&block_inputs(&p, n), 1e-2).unwrap();
        assert_eq!(
            out_bits(&b.outputs()),
            expected[i],
            "diverged after restore, block {n}"
        );
    }
    // Every truncation is refused.
    for len in 0..bytes.len() {
        let mut c = plant(PlantParams::default());
        assert!(
            c.load(&mut StateReader::new(&bytes[..len])).is_err(),
            "truncated to {len} accepted"
        );
    }
}

#[test]
fn persist_round_trip_with_every_model() {
    persist_round_trip(all_models(0.0));
    persist_round_trip(PlantParams {
        payload_model: PayloadModel::PaperCase2,
        wind_model: WindModel::PaperWhiteNoise,
        disturbance_as_force: true,
        push_count: 5,
        push_window: 2.0,
        measurement_noise: true,
        seed: -3,
        ..PlantParams::default()
    });
}

#[test]
fn persist_rejects_foreign_and_invalid_states() {
    let pl = plant(PlantParams::default());
    let mut w = StateWriter::new();
    pl.save(&mut w);
    let good = w.into_bytes();
    let mut bad_tag = good.clone();
    bad_tag[0] ^= 0xFF;
    let mut c = pl.clone();
    let e = c.load(&mut StateReader::new(&bad_tag)).unwrap_err();
    assert!(e.0.contains("tag"), "{e}");
    let mut bad_version = good.clone();
    bad_version[4] = 99;
    let e = c.load(&mut StateReader::new(&bad_version)).unwrap_err();
    assert!(e.0.contains("version 99"), "{e}");
    // m is the first parameter (after tag and version): make it negative.
    let mut bad_param = good.clone();
    bad_param[8..16].copy_from_slice(&(-1.0f64).to_bits().to_le_bytes());
    let e = c.load(&mut StateReader::new(&bad_param)).unwrap_err();
    assert!(e.0.contains("Parameter m = -1"), "{e}");
    // A failed load leaves the plant untouched here (it loads into locals first).
    assert_eq!(*c.params(), PlantParams::default());
}

#[test]
fn reset_returns_to_the_initial_state() {
    let p = all_models(0.0);
    let fresh = plant(p.clone());
    let mut pl = fresh.clone();
    let mut first = Vec::new();
    for n in 0..50 {
        pl.step(&block_inputs(&p, n), 1e-2).unwrap();
        first.push(out_bits(&pl.outputs()));
    }
    pl.reset();
    assert_eq!(pl.time(), 0.0);
    assert_eq!(out_bits(&pl.outputs()), out_bits(&fresh.outputs()));
    for (n, want) in first.iter().enumerate() {
        pl.step(&block_inputs(&p, n), 1e-2).unwrap();
        assert_eq!(&out_bits(&pl.outputs()), want);
    }
}
