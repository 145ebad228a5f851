//! Mission identity: the FNV-1a hash plans and knowledge snapshots carry. See the module docs of [`super`].

use super::*;

/// FNV-1a, 64 bits: offset basis.
pub(super) const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a, 64 bits: prime.
pub(super) const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a over bytes fed in order.
pub(super) struct Fnv1a(u64);

impl Fnv1a {
    // Not inlined: about 50 call sites, each an unrolled 64-bit multiply
    // loop when inlined (4 KB of flash on a Cortex-M4 instead of under 1 KB).
    #[inline(never)]
    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(FNV_PRIME);
        }
    }
    fn u8(&mut self, v: u8) {
        self.bytes(&[v]);
    }
    fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.u32(v.to_bits());
    }
}

/// The identity of mission `m` ([`Mission::identity`] returns it, computed
/// once when the mission is built): the 64-bit FNV-1a hash of its content
/// in this order, integers little-endian, every `f32` by its bits, `bool` one byte 0/1:
///
/// 1. grid: width, height (u16), `cell_m`, then one byte per cell, 1 valid / 0 not;
/// 2. the POC map, one `f32` per cell;
/// 3. `altitude_step_m`, `pod`; energy: budget, per metre, per degree;
/// 4. radio: the 15 `f32` of [`RadioParams`] in declaration order, then the
///    mode: 0 (radio) or 1 followed by `range_m` (distance);
/// 5. cooperation: `w1`, `w2`, `role_based`, reward (u8: none 0, csi 1, vom 2,
///    both 3), `uavs_relay`, `entities_relay`, `global_rendezvous`,
///    `n_meetings` (u32), `t_sys`, `discount`;
/// 6. the AoI: count (u16), then each vertex's cell (u16);
/// 7. the agents: count (u16), then per agent its kind (u8: uav 0, static 1,
///    mobile 2) and cell (u16, 0xFFFF for none);
/// 8. the start: `s0` (u16), then per agent its energy (`f32`), heading (u8,
///    0xFF for none), start visited, last exchanges (two u16);
/// 9. the geographic frame ([`Mission::geo`]), only when the mission has one:
///    a byte 1, then the bits (u64) of its origin latitude, origin longitude,
///    rotation and home altitude. A mission without a frame hashes nothing
///    here: its identity is the one it had before missions carried frames.
///
/// Everything a mission message carries, and the start state a remainder
/// mission adds: a mission decoded from its exact message ([`Form::Full`])
/// has the identity of the one encoded. Integer and bit operations only, no
/// floating-point arithmetic or formatting: identical on every target.
pub fn mission_identity(m: &Mission) -> u64 {
    let mut h = Fnv1a(FNV_OFFSET);
    let g = m.grid();
    h.u16(g.width());
    h.u16(g.height());
    h.f32(g.cell_m());
    for &v in g.valid_mask() {
        h.u8(u8::from(v));
    }
    for &p in m.poc_map() {
        h.f32(p);
    }
    h.f32(m.altitude_step_m());
    h.f32(m.sensor().pod());
    let e = m.energy();
    for v in [e.budget, e.per_metre, e.per_degree] {
        h.f32(v);
    }
    let r = m.link().params();
    for v in [
        r.tx_power_dbm,
        r.tx_gain_dbi,
        r.rx_gain_dbi,
        r.frequency_hz,
        r.sensitivity_dbm,
        r.path_loss_exponent,
        r.reference_distance_m,
        r.system_loss_db,
        r.fade_margin_db,
        r.shadowing_sigma_db,
        r.link_probability,
        r.reference_loss_db,
        r.speed_of_light,
        r.csi_k,
        r.csi_eps,
    ] {
        h.f32(v);
    }
    match r.mode {
        LinkMode::Radio => h.u8(0),
        LinkMode::Distance { range_m } => {
            h.u8(1);
            h.f32(range_m);
        }
    }
    let c = m.cooperation();
    h.f32(c.w1);
    h.f32(c.w2);
    h.u8(u8::from(c.role_based));
    h.u8(c.reward as u8);
    h.u8(u8::from(c.uavs_relay));
    h.u8(u8::from(c.entities_relay));
    h.u8(u8::from(c.global_rendezvous));
    h.u32(c.n_meetings);
    h.f32(c.t_sys);
    h.f32(c.discount);
    h.u16(m.aoi().len() as u16);
    for &v in m.aoi() {
        h.u16(v);
    }
    h.u16(m.agents().len() as u16);
    for a in m.agents() {
        h.u8(a.kind as u8);
        h.u16(a.cell.unwrap_or(0xFFFF));
    }
    h.u16(m.s0());
    for i in 0..m.agents().len() {
        if let Some(a) = m.agent_start(i) {
            h.f32(a.energy);
            h.u8(a.heading.unwrap_or(0xFF));
            h.u8(u8::from(a.start_visited));
            h.u16(a.last_etd);
            h.u16(a.last_relay);
        }
    }
    if let Some(f) = m.geo() {
        h.u8(1);
        for v in [
            f.origin_lat_deg,
            f.origin_lon_deg,
            f.rotation_deg,
            f.home_alt_m,
        ] {
            h.bytes(&v.to_bits().to_le_bytes());
        }
    }
    h.0
}

/// Checks that a message's mission identity `found` is `m`'s.
pub(super) fn check_mission(m: &Mission, found: u64) -> Result<(), WireError> {
    let expected = m.identity();
    if found != expected {
        return Err(WireError::WrongMission { expected, found });
    }
    Ok(())
}
