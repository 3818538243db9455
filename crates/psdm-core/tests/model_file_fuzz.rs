//! The model-file parser on any bytes: never a panic; a valid file with one data
//! byte flipped or cut short is always refused (the checksum), never loaded.

use proptest::prelude::*;
use psdm_core::{Demo, Gamma, Model, PredictiveSDM, SdmConfig};
use serde_json::json;

fn valid() -> Vec<u8> {
    let p: Vec<f64> = (0..40 * 3).map(|i| (i as f64 * 0.3).sin()).collect();
    let m: Vec<f64> = (0..40 * 2).map(|i| (i as f64 * 0.7).cos()).collect();
    let cfg = SdmConfig { locations: 8, input_dim: 3, output_dim: 2, ..SdmConfig::default() };
    let mut mem = PredictiveSDM::new(cfg, 2, Gamma::Uniform).unwrap();
    mem.fit(&[Demo::new(&p, &m, 3, 2, 0).unwrap()], 1, false).unwrap();
    Model::Predictive(mem).to_bytes(&json!({"note": "fuzz"})).unwrap()
}

/// Where the array bytes start: 8 bytes of header length, then the header.
fn data_start(bytes: &[u8]) -> usize {
    8 + u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn any_bytes_are_refused_or_loaded_without_a_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
        let _ = Model::from_bytes(&bytes, "fuzz");
    }

    #[test]
    fn a_flipped_data_byte_is_refused(at in 0.0f64..1.0, bit in 0u8..8) {
        let mut bytes = valid();
        let start = data_start(&bytes);
        let i = start + ((bytes.len() - start) as f64 * at) as usize;
        let last = bytes.len() - 1;
        bytes[i.min(last)] ^= 1 << bit;
        prop_assert!(Model::from_bytes(&bytes, "fuzz").is_err());
    }

    #[test]
    fn a_mutated_header_never_panics(at in 0usize..4096, byte in any::<u8>(), cut in 0usize..8192) {
        let mut bytes = valid();
        let i = at % bytes.len();
        bytes[i] = byte;
        let _ = Model::from_bytes(&bytes, "fuzz");
        bytes.truncate(cut.min(bytes.len()));
        let _ = Model::from_bytes(&bytes, "fuzz");
    }

    #[test]
    fn a_wrong_header_length_is_refused(len in any::<u64>()) {
        let mut bytes = valid();
        let real = data_start(&bytes) as u64 - 8;
        prop_assume!(len != real);
        bytes[..8].copy_from_slice(&len.to_le_bytes());
        prop_assert!(Model::from_bytes(&bytes, "fuzz").is_err());
    }
}

#[test]
fn the_valid_file_loads() {
    assert!(Model::from_bytes(&valid(), "fuzz").is_ok());
}
