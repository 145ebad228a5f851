//! Helpers shared by the fuzz targets.

pub mod flight;
pub mod geo;

use nartplan_core::wire;
use nartplan_core::Mission;

/// A whole message of `kind` around `payload` (the kind's format version),
/// with a correct CRC.
pub fn seal(kind: u8, payload: &[u8]) -> Vec<u8> {
    seal_version(
        kind,
        wire::Kind::from_u8(kind).map_or(wire::VERSION, |k| k.version()),
        payload,
    )
}

/// A whole message of `kind` in format version `version` around `payload`,
/// with a correct CRC.
pub fn seal_version(kind: u8, version: u8, payload: &[u8]) -> Vec<u8> {
    let mut v = wire::MAGIC.to_vec();
    v.push(version);
    v.push(kind);
    v.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    v.extend_from_slice(payload);
    let crc = wire::crc32(&v);
    v.extend_from_slice(&crc.to_le_bytes());
    v
}

/// Two missions agree in everything a mission message carries; the POC maps
/// bit for bit when `exact` (a compact map re-quantised may differ by a step).
pub fn assert_same_mission(a: &Mission, b: &Mission, exact: bool) {
    let (ga, gb) = (a.grid(), b.grid());
    assert_eq!((ga.width(), ga.height()), (gb.width(), gb.height()));
    assert_eq!(ga.cell_m().to_bits(), gb.cell_m().to_bits());
    assert_eq!(ga.valid_mask(), gb.valid_mask());
    if exact {
        for (x, y) in a.poc_map().iter().zip(b.poc_map()) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
        assert_eq!(a.identity(), b.identity());
    } else {
        let max = a.poc_map().iter().copied().fold(0.0f32, f32::max) as f64;
        for (&x, &y) in a.poc_map().iter().zip(b.poc_map()) {
            let err = x as f64 - y as f64;
            assert!(err >= 0.0 && err <= max * (2f64.powi(-16) + 2f64.powi(-23)) + 2f64.powi(-149));
        }
    }
    assert_eq!(a.sensor().pod().to_bits(), b.sensor().pod().to_bits());
    assert_eq!(a.energy(), b.energy());
    assert_eq!(
        format!("{:?}", a.link().params()),
        format!("{:?}", b.link().params())
    );
    assert_eq!(a.cooperation(), b.cooperation());
    assert_eq!(a.agents(), b.agents());
    assert_eq!(a.aoi(), b.aoi());
    assert_eq!(a.route(), b.route());
    // The frame bit for bit.
    let bits = |m: &Mission| m.geo().map(nartplan_core::geo::StoredFrame::from);
    assert_eq!(bits(a), bits(b));
}
