//! The arena and navigator-file parsers on any input: an error or a value, never
//! a panic. Mutations of a valid arena put odd values (NaN, infinities, negative,
//! huge, empty arrays, strings) where numbers go.

use proptest::prelude::*;
use psdm_sim::Arena;

const ARENA: &str = include_str!("../../../python/psdm/arenas/aliasing.toml");

fn odd_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("1e308".to_string()),
        Just("99999999999999999999".to_string()),
        Just("[]".to_string()),
        Just("[1.0, 2.0, 3.0]".to_string()),
        Just("\"x\"".to_string()),
        Just("true".to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn any_text_is_refused_or_parsed_without_a_panic(text in "\\PC{0,400}") {
        let _ = Arena::from_toml(&text, "fuzz");
    }

    #[test]
    fn a_valid_arena_with_one_value_replaced_never_panics(line in 0usize..200, value in odd_value()) {
        let lines: Vec<&str> = ARENA.lines().collect();
        let i = line % lines.len();
        let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        if let Some((key, _)) = lines[i].split_once('=') {
            out[i] = format!("{key}= {value}");
        }
        let _ = Arena::from_toml(&out.join("\n"), "fuzz");
    }

    #[test]
    fn a_valid_arena_with_lines_dropped_never_panics(drop in proptest::collection::vec(0usize..200, 1..6)) {
        let kept: Vec<&str> =
            ARENA.lines().enumerate().filter(|(i, _)| !drop.contains(i)).map(|(_, l)| l).collect();
        let _ = Arena::from_toml(&kept.join("\n"), "fuzz");
    }

    #[test]
    fn any_bytes_are_not_a_navigator(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        let _ = psdm_sim::navigator::file::from_bytes(&bytes, "fuzz");
    }
}

#[test]
fn the_valid_arena_parses() {
    Arena::from_toml(ARENA, "aliasing.toml").unwrap();
}
