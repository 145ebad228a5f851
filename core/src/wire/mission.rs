//! The mission message (full and compact forms, format versions 1 and 2). See the module docs of [`super`].

use super::*;

pub(super) const VALID_BYTES: usize = MAX_CELLS.div_ceil(8);

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) struct EnergyWire {
    budget: f32,
    per_metre: f32,
    per_degree: f32,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) enum ModeWire {
    Radio,
    Distance { range_m: f32 },
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) struct RadioWire {
    tx_power_dbm: f32,
    tx_gain_dbi: f32,
    rx_gain_dbi: f32,
    frequency_hz: f32,
    sensitivity_dbm: f32,
    path_loss_exponent: f32,
    reference_distance_m: f32,
    system_loss_db: f32,
    fade_margin_db: f32,
    shadowing_sigma_db: f32,
    link_probability: f32,
    reference_loss_db: f32,
    speed_of_light: f32,
    csi_k: f32,
    csi_eps: f32,
    mode: ModeWire,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) enum RewardWire {
    None,
    Csi,
    Vom,
    Both,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) struct CooperationWire {
    w1: f32,
    w2: f32,
    role_based: bool,
    reward: RewardWire,
    uavs_relay: bool,
    entities_relay: bool,
    global_rendezvous: bool,
    n_meetings: u32,
    t_sys: f32,
    discount: f32,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) enum AgentKindWire {
    Uav,
    StaticEntity,
    MobileEntity,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) struct AgentWire {
    kind: AgentKindWire,
    /// `(x, y)`.
    cell: Option<(u16, u16)>,
}

/// POC values of the valid cells, in cell order.
// Decoded once per message by value; boxing is not available without alloc.
#[allow(clippy::large_enum_variant)]
#[derive(Serialize, Deserialize, MaxSize, Clone, Debug, PartialEq)]
pub(super) enum PocWire {
    /// Every valid cell holds this value.
    Uniform(f32),
    /// One exact value per valid cell.
    Exact(Bounded<f32, MAX_CELLS>),
    /// One `U0F16` fraction of `scale` per valid cell, little-endian bits.
    Quantised {
        scale: f32,
        q: Bounded<[u8; 2], MAX_CELLS>,
    },
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Debug, PartialEq)]
pub(super) struct MissionWire {
    width: u16,
    height: u16,
    cell_m: f32,
    altitude_step_m: f32,
    /// Valid mask, one bit per cell (bit `c % 8` of byte `c / 8`); `None` = all valid.
    valid: Option<Bounded<u8, VALID_BYTES>>,
    pod: f32,
    energy: EnergyWire,
    radio: RadioWire,
    cooperation: CooperationWire,
    /// `(x, y)`; empty = the grid's default corners.
    aoi: Bounded<(u16, u16), MAX_AOI_VERTICES>,
    agents: Bounded<AgentWire, MAX_AGENTS>,
    poc: PocWire,
}

/// A mission's geographic frame (mission format version 2): the four `f64`
/// of [`GeoFrame`], each its 8 bytes little-endian (postcard's `f64`), so
/// the frame comes back bit for bit.
#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) struct GeoWire {
    origin_lat_deg: f64,
    origin_lon_deg: f64,
    rotation_deg: f64,
    home_alt_m: f64,
}

impl GeoWire {
    fn of(f: GeoFrame) -> GeoWire {
        GeoWire {
            origin_lat_deg: f.origin_lat_deg,
            origin_lon_deg: f.origin_lon_deg,
            rotation_deg: f.rotation_deg,
            home_alt_m: f.home_alt_m,
        }
    }

    /// The frame, checked by [`GeoFrame::new`].
    fn frame(self) -> Result<GeoFrame, WireError> {
        GeoFrame::new(
            self.origin_lat_deg,
            self.origin_lon_deg,
            self.rotation_deg,
            self.home_alt_m,
        )
        .map_err(WireError::InvalidFrame)
    }
}

/// The payload of a mission message of format version 2: the version-1
/// content, then the frame, then the identity of the mission it was encoded
/// from ([`Mission::identity`], little-endian): a receiver's decoded mission
/// takes it, so the plans and knowledge of the sender's mission load there,
/// also from the compact form, whose quantised POC map would hash otherwise,
/// and from the exact form of a mission that came in the compact form (a
/// relay: the first sender's identity travels on).
#[derive(Serialize)]
pub(super) struct MissionV2<'a> {
    body: &'a MissionWire,
    geo: Option<GeoWire>,
    identity: [u8; 8],
}

pub(super) fn reward_wire(r: Reward) -> RewardWire {
    match r {
        Reward::None => RewardWire::None,
        Reward::Csi => RewardWire::Csi,
        Reward::Vom => RewardWire::Vom,
        Reward::Both => RewardWire::Both,
    }
}

pub(super) fn reward_of(r: RewardWire) -> Reward {
    match r {
        RewardWire::None => Reward::None,
        RewardWire::Csi => Reward::Csi,
        RewardWire::Vom => Reward::Vom,
        RewardWire::Both => Reward::Both,
    }
}

/// The default AoI of a grid (its corners when all valid), as the builder derives it.
pub(super) fn default_aoi(m: &Mission) -> heapless::Vec<Cell, 4> {
    let g = m.grid();
    let (w, h) = (g.width() as i32 - 1, g.height() as i32 - 1);
    let corners = [(0, 0), (w, 0), (w, h), (0, h)];
    let mut out = heapless::Vec::new();
    if corners.iter().all(|&(x, y)| g.valid_cell(x, y).is_ok()) {
        for &(x, y) in &corners {
            if let Ok(c) = g.valid_cell(x, y) {
                if out.last() != Some(&c) && out.first() != Some(&c) {
                    let _ = out.push(c);
                }
            }
        }
    }
    out
}

/// Quantises `poc` (<= `scale`) to a `U0F16` fraction of `scale`, rounding down.
pub(super) fn quantise(poc: f32, scale: f32) -> u16 {
    if scale.is_nan() || poc.is_nan() || scale <= 0.0 || poc <= 0.0 {
        return 0;
    }
    let mut q = U0F16::saturating_from_num(poc / scale).to_bits();
    while q > 0 && dequantise(q, scale) > poc {
        q -= 1;
    }
    q
}

/// The value of quantised bits `q` of `scale`.
pub(super) fn dequantise(q: u16, scale: f32) -> f32 {
    U0F16::from_bits(q).to_num::<f32>() * scale
}

impl MissionWire {
    fn of(m: &Mission, form: Form) -> MissionWire {
        let g = m.grid();
        let n = g.len();
        let valid = if g.n_valid() == n {
            None
        } else {
            let mut bytes = [0u8; VALID_BYTES];
            for c in 0..n {
                if g.is_valid(c as Cell) {
                    bytes[c / 8] |= 1 << (c % 8);
                }
            }
            Some(Bounded::from_iter(bytes[..n.div_ceil(8)].iter().copied()))
        };
        let xy = |c: Cell| g.xy(c);
        let aoi = if m.aoi() == default_aoi(m).as_slice() {
            Bounded::new()
        } else {
            Bounded::from_iter(m.aoi().iter().map(|&c| xy(c)))
        };
        let agents = Bounded::from_iter(m.agents().iter().map(|a| AgentWire {
            kind: match a.kind {
                AgentKind::Uav => AgentKindWire::Uav,
                AgentKind::StaticEntity => AgentKindWire::StaticEntity,
                AgentKind::MobileEntity => AgentKindWire::MobileEntity,
            },
            cell: a.cell.map(xy),
        }));
        let map = m.poc_map();
        let mut valid_values = (0..n).filter(|&c| g.is_valid(c as Cell)).map(|c| map[c]);
        let first = valid_values.next().unwrap_or(0.0);
        let uniform = valid_values.all(|v| v.to_bits() == first.to_bits());
        let values = || (0..n).filter(|&c| g.is_valid(c as Cell)).map(|c| map[c]);
        let poc = if uniform {
            PocWire::Uniform(first)
        } else {
            match form {
                Form::Full => PocWire::Exact(Bounded::from_iter(values())),
                Form::Compact => {
                    let scale = values().fold(0.0f32, f32::max);
                    PocWire::Quantised {
                        scale,
                        q: Bounded::from_iter(values().map(|v| quantise(v, scale).to_le_bytes())),
                    }
                }
            }
        };
        let e = m.energy();
        let r = m.link().params();
        let c = m.cooperation();
        MissionWire {
            width: g.width(),
            height: g.height(),
            cell_m: g.cell_m(),
            altitude_step_m: m.altitude_step_m(),
            valid,
            pod: m.sensor().pod(),
            energy: EnergyWire {
                budget: e.budget,
                per_metre: e.per_metre,
                per_degree: e.per_degree,
            },
            radio: RadioWire {
                tx_power_dbm: r.tx_power_dbm,
                tx_gain_dbi: r.tx_gain_dbi,
                rx_gain_dbi: r.rx_gain_dbi,
                frequency_hz: r.frequency_hz,
                sensitivity_dbm: r.sensitivity_dbm,
                path_loss_exponent: r.path_loss_exponent,
                reference_distance_m: r.reference_distance_m,
                system_loss_db: r.system_loss_db,
                fade_margin_db: r.fade_margin_db,
                shadowing_sigma_db: r.shadowing_sigma_db,
                link_probability: r.link_probability,
                reference_loss_db: r.reference_loss_db,
                speed_of_light: r.speed_of_light,
                csi_k: r.csi_k,
                csi_eps: r.csi_eps,
                mode: match r.mode {
                    LinkMode::Radio => ModeWire::Radio,
                    LinkMode::Distance { range_m } => ModeWire::Distance { range_m },
                },
            },
            cooperation: CooperationWire {
                w1: c.w1,
                w2: c.w2,
                role_based: c.role_based,
                reward: reward_wire(c.reward),
                uavs_relay: c.uavs_relay,
                entities_relay: c.entities_relay,
                global_rendezvous: c.global_rendezvous,
                n_meetings: c.n_meetings,
                t_sys: c.t_sys,
                discount: c.discount,
            },
            aoi,
            agents,
            poc,
        }
    }

    /// Rebuilds the mission (with its frame `geo`) through [`MissionBuilder`]
    /// validation into `out`.
    fn build_into(
        &self,
        kind: Kind,
        geo: Option<GeoFrame>,
        out: &mut Mission,
    ) -> Result<(), WireError> {
        let n = self.width as usize * self.height as usize;
        if self.width == 0 || self.height == 0 {
            return Err(Error::EmptyGrid.into());
        }
        if n > MAX_CELLS {
            return Err(Error::CapacityExceeded {
                what: Item::Cells,
                limit: MAX_CELLS,
                requested: n,
            }
            .into());
        }
        // Valid mask.
        let mut valid = [true; MAX_CELLS];
        let has_mask = match &self.valid {
            None => false,
            Some(bits) => {
                let bits = bits.get(Item::CellValues)?;
                if bits.len() != n.div_ceil(8) {
                    return Err(Error::CellCountMismatch {
                        expected: n,
                        got: bits.len() * 8,
                    }
                    .into());
                }
                for (c, v) in valid.iter_mut().enumerate().take(n) {
                    *v = bits[c / 8] & (1 << (c % 8)) != 0;
                }
                // Padding bits past the last cell must be zero.
                if n % 8 != 0 && bits[n / 8] >> (n % 8) != 0 {
                    return Err(WireError::Malformed);
                }
                true
            }
        };
        let n_valid = valid[..n].iter().filter(|v| **v).count();
        // POC of the valid cells, expanded to every cell.
        let mut poc = [0.0f32; MAX_CELLS];
        let mut fill = |values: &mut dyn Iterator<Item = f32>, got: usize| {
            if got != n_valid {
                return Err(WireError::from(Error::CellCountMismatch {
                    expected: n_valid,
                    got,
                }));
            }
            for (p, _) in poc[..n].iter_mut().zip(&valid[..n]).filter(|(_, v)| **v) {
                *p = values.next().unwrap_or(0.0);
            }
            Ok(())
        };
        match (&self.poc, kind) {
            (PocWire::Uniform(v), _) => fill(&mut core::iter::repeat(*v), n_valid)?,
            (PocWire::Exact(values), Kind::Mission) => {
                let values = values.get(Item::CellValues)?;
                fill(&mut values.iter().copied(), values.len())?
            }
            (PocWire::Quantised { scale, q }, Kind::MissionCompact) => {
                let q = q.get(Item::CellValues)?;
                let scale = *scale;
                if !(scale.is_finite() && scale >= 0.0) {
                    return Err(Error::OutOfRange {
                        what: crate::Param::PocTotal,
                        value: scale,
                        min: 0.0,
                        max: f32::MAX,
                        bounds: crate::Bounds::Closed,
                    }
                    .into());
                }
                let mut it = q.iter().map(|b| dequantise(u16::from_le_bytes(*b), scale));
                fill(&mut it, q.len())?
            }
            // An exact map in a compact message or the reverse.
            _ => return Err(WireError::Malformed),
        }
        let aoi = self.aoi.get(Item::AoiVertices)?;
        let agents = self.agents.get(Item::Agents)?;

        let mut b = MissionBuilder::new(self.width, self.height, self.cell_m);
        b.valid = if has_mask { Some(&valid[..n]) } else { None };
        b.altitude_step_m = self.altitude_step_m;
        b.poc = PocSource::Table {
            values: &poc[..n],
            total: None,
        };
        b.pod = self.pod;
        b.energy = EnergyModel {
            budget: self.energy.budget,
            per_metre: self.energy.per_metre,
            per_degree: self.energy.per_degree,
        };
        let r = &self.radio;
        b.radio = RadioParams {
            tx_power_dbm: r.tx_power_dbm,
            tx_gain_dbi: r.tx_gain_dbi,
            rx_gain_dbi: r.rx_gain_dbi,
            frequency_hz: r.frequency_hz,
            sensitivity_dbm: r.sensitivity_dbm,
            path_loss_exponent: r.path_loss_exponent,
            reference_distance_m: r.reference_distance_m,
            system_loss_db: r.system_loss_db,
            fade_margin_db: r.fade_margin_db,
            shadowing_sigma_db: r.shadowing_sigma_db,
            link_probability: r.link_probability,
            reference_loss_db: r.reference_loss_db,
            speed_of_light: r.speed_of_light,
            csi_k: r.csi_k,
            csi_eps: r.csi_eps,
            mode: match r.mode {
                ModeWire::Radio => LinkMode::Radio,
                ModeWire::Distance { range_m } => LinkMode::Distance { range_m },
            },
        };
        let c = &self.cooperation;
        b.cooperation = Cooperation {
            w1: c.w1,
            w2: c.w2,
            role_based: c.role_based,
            reward: reward_of(c.reward),
            uavs_relay: c.uavs_relay,
            entities_relay: c.entities_relay,
            global_rendezvous: c.global_rendezvous,
            n_meetings: c.n_meetings,
            t_sys: c.t_sys,
            discount: c.discount,
        };
        for &(x, y) in aoi {
            b.aoi_vertex(x as i32, y as i32)?;
        }
        for a in agents {
            let spec = AgentSpec {
                kind: match a.kind {
                    AgentKindWire::Uav => AgentKind::Uav,
                    AgentKindWire::StaticEntity => AgentKind::StaticEntity,
                    AgentKindWire::MobileEntity => AgentKind::MobileEntity,
                },
                cell: a.cell.map(|(x, y)| (x as i32, y as i32)),
            };
            // Capacity checked by `get` above.
            let _ = b.agents.push(spec);
        }
        b.geo = geo;
        b.build_into(out)?;
        Ok(())
    }
}

/// Encodes `m` (its configuration and POC map) into `out`; returns the message length.
///
/// [`Form::Full`] round-trips exactly; [`Form::Compact`] quantises the POC
/// map (module docs). At most [`MISSION_MAX_BYTES`] bytes.
pub fn encode_mission(m: &Mission, form: Form, out: &mut [u8]) -> Result<usize, WireError> {
    let kind = match form {
        Form::Full => Kind::Mission,
        Form::Compact => Kind::MissionCompact,
    };
    let body = MissionWire::of(m, form);
    let wire = MissionV2 {
        body: &body,
        geo: m.geo().map(GeoWire::of),
        identity: m.identity().to_le_bytes(),
    };
    seal(kind, &wire, out)
}

/// Decodes a mission message (either form) and builds it into `out` through
/// [`MissionBuilder`] validation, its frame through [`GeoFrame::new`]
/// ([`WireError::InvalidFrame`]); returns the form it was sent in. A message
/// of format version 1 is a mission without a frame. On error `out` is left
/// as it was.
pub fn decode_mission(bytes: &[u8], out: &mut Mission) -> Result<Form, WireError> {
    let env = open_kind(bytes, &[Kind::Mission, Kind::MissionCompact])?;
    // `open` checked the version byte: 1 or 2.
    let version = bytes[4];
    let (wire, rest) = match postcard::take_from_bytes::<MissionWire>(env.payload) {
        Ok(v) => v,
        Err(_) => return Err(WireError::Malformed),
    };
    let (geo, identity) = if version == 1 {
        if !rest.is_empty() {
            return Err(WireError::Malformed);
        }
        (None, None)
    } else {
        let (geo, identity) = take_all::<(Option<GeoWire>, [u8; 8])>(rest)?;
        let geo = match geo {
            None => None,
            Some(g) => Some(g.frame()?),
        };
        (geo, Some(u64::from_le_bytes(identity)))
    };
    wire.build_into(env.kind, geo, out)?;
    // Both forms take the sender's identity: the compact form's quantised map
    // would hash otherwise, and so would the exact form relayed by a
    // receiver of the compact one (its content is the quantised map, its
    // identity the first sender's). For a mission as built the exact form's
    // content hashes to the identity it carries.
    if let Some(id) = identity {
        out.adopt_identity(id);
    }
    Ok(if env.kind == Kind::Mission {
        Form::Full
    } else {
        Form::Compact
    })
}
