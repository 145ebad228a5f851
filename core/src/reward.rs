//! Cooperation configuration, use cases and the cooperation reward (SPEC sections 9 and 14).

use crate::error::{check_range, Bounds, Param, Result};

/// Ablation variant of the cooperation reward (SPEC section 9).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Reward {
    /// `C_i = 0`.
    None = 0,
    /// Each VoM factor replaced by 1: `C_i = w1 CSI^ETD + w2 CSI^R`.
    Csi = 1,
    /// Each CSI factor replaced by 1: `C_i = w1 VoM^ETD + w2 VoM^R`.
    Vom = 2,
    /// The full formula `w1 VoM^ETD CSI^ETD + w2 VoM^R CSI^R`.
    Both = 3,
}

impl Reward {
    /// From its mission-file name: "none" | "csi" | "vom" | "both".
    pub fn from_name(s: &str) -> Option<Reward> {
        Some(match s {
            "none" => Reward::None,
            "csi" => Reward::Csi,
            "vom" => Reward::Vom,
            "both" => Reward::Both,
            _ => return None,
        })
    }
    /// Its mission-file name.
    pub const fn name(self) -> &'static str {
        match self {
            Reward::None => "none",
            Reward::Csi => "csi",
            Reward::Vom => "vom",
            Reward::Both => "both",
        }
    }
}

/// The use cases and baselines of SPEC section 14.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum UseCase {
    /// No cooperation.
    BaselineA = 0,
    /// Global rendezvous at fixed steps, distance-only links (10 m).
    BaselineB = 1,
    /// Global rendezvous at fixed steps, radio links.
    BaselineC = 2,
    /// Multi-UAV group: UAVs relay for each other.
    Mug = 3,
    /// A static external entity is the relay.
    StaticEntity = 4,
    /// A mobile external entity and the UAVs are relays.
    MobileEntity1 = 5,
    /// As `MobileEntity1` with the role-based behaviour loop.
    MobileEntity2 = 6,
}

/// All use cases, in SPEC order.
pub const USE_CASES: [UseCase; 7] = [
    UseCase::BaselineA,
    UseCase::BaselineB,
    UseCase::BaselineC,
    UseCase::Mug,
    UseCase::StaticEntity,
    UseCase::MobileEntity1,
    UseCase::MobileEntity2,
];

impl UseCase {
    /// Its mission-file name.
    pub const fn name(self) -> &'static str {
        match self {
            UseCase::BaselineA => "baseline-a",
            UseCase::BaselineB => "baseline-b",
            UseCase::BaselineC => "baseline-c",
            UseCase::Mug => "mug",
            UseCase::StaticEntity => "s-ee",
            UseCase::MobileEntity1 => "m-ee1",
            UseCase::MobileEntity2 => "m-ee2",
        }
    }
    /// From its mission-file name.
    pub fn from_name(s: &str) -> Option<UseCase> {
        USE_CASES.iter().copied().find(|u| u.name() == s)
    }
    /// Whether the use case's links are distance-only (Baseline B).
    pub const fn distance_only(self) -> bool {
        matches!(self, UseCase::BaselineB)
    }
    /// The use case whose settings `c` are (SPEC section 14): the one whose
    /// [`UseCase::cooperation`] has the same weights, role-based loop,
    /// reward and relays (`n_meetings`, `T_sys` and the discount are free
    /// in every use case). Baselines B and C differ only by their links:
    /// `distance_only` picks B. `None` when no use case has these settings
    /// (overridden weights, an ablation reward, ...).
    pub fn of(c: &Cooperation, distance_only: bool) -> Option<UseCase> {
        USE_CASES.into_iter().find(|uc| {
            let u = uc.cooperation();
            u.w1 == c.w1
                && u.w2 == c.w2
                && u.role_based == c.role_based
                && u.reward == c.reward
                && u.uavs_relay == c.uavs_relay
                && u.entities_relay == c.entities_relay
                && u.global_rendezvous == c.global_rendezvous
                && (!u.global_rendezvous || uc.distance_only() == distance_only)
        })
    }

    /// The cooperation settings of this use case (SPEC section 14).
    pub const fn cooperation(self) -> Cooperation {
        let base = Cooperation::NONE;
        match self {
            UseCase::BaselineA => base,
            UseCase::BaselineB | UseCase::BaselineC => Cooperation {
                global_rendezvous: true,
                ..base
            },
            UseCase::Mug => Cooperation {
                w1: 1.0,
                uavs_relay: true,
                ..base
            },
            UseCase::StaticEntity => Cooperation {
                w2: 1.0,
                entities_relay: true,
                ..base
            },
            UseCase::MobileEntity1 => Cooperation {
                w1: 0.3,
                w2: 0.7,
                uavs_relay: true,
                entities_relay: true,
                ..base
            },
            UseCase::MobileEntity2 => Cooperation {
                w1: 0.3,
                w2: 0.7,
                uavs_relay: true,
                entities_relay: true,
                role_based: true,
                ..base
            },
        }
    }
}

/// How the team cooperates (SPEC sections 8 and 9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cooperation {
    /// Weight of the explorer term.
    pub w1: f32,
    /// Weight of the relay term.
    pub w2: f32,
    /// Role-based behaviour loop: separate VoMs for explorer and relay exchanges.
    pub role_based: bool,
    /// Ablation variant.
    pub reward: Reward,
    /// Whether UAVs count as relays.
    pub uavs_relay: bool,
    /// Whether external entities count as relays (they always do in practice).
    pub entities_relay: bool,
    /// Fixed global rendezvous steps with a penalty (Baselines B and C).
    pub global_rendezvous: bool,
    /// Reference number of meetings `n_meetings` (>= 1).
    pub n_meetings: u32,
    /// Update period `T_sys`, steps.
    pub t_sys: f32,
    /// Discount `eps_J` of the objective, per step.
    pub discount: f32,
}

impl Cooperation {
    /// No cooperation term at all (Baseline A): `J = E`.
    pub const NONE: Cooperation = Cooperation {
        w1: 0.0,
        w2: 0.0,
        role_based: false,
        reward: Reward::Both,
        uavs_relay: false,
        entities_relay: true,
        global_rendezvous: false,
        n_meetings: 4,
        t_sys: 1.0,
        discount: 0.01,
    };

    /// Checks the weights and the discount (VoM parameters are checked by [`crate::vom::Vom::new`]).
    pub fn validate(&self) -> Result<()> {
        check_range(Param::W1, self.w1, -1.0e6, 1.0e6, Bounds::Closed)?;
        check_range(Param::W2, self.w2, -1.0e6, 1.0e6, Bounds::Closed)?;
        check_range(Param::Discount, self.discount, 0.0, 100.0, Bounds::Closed)?;
        Ok(())
    }

    /// Whether the objective has any cooperation term (else `J = E`).
    pub fn has_reward(&self) -> bool {
        self.reward != Reward::None && (self.w1 != 0.0 || self.w2 != 0.0)
    }
}

impl Reward {
    /// Which factors of `w * VoM * CSI` this variant keeps, decided once for many terms.
    #[inline]
    pub const fn factors(self) -> RewardFactors {
        RewardFactors {
            on: !matches!(self, Reward::None),
            vom: matches!(self, Reward::Vom | Reward::Both),
            csi: matches!(self, Reward::Csi | Reward::Both),
        }
    }
}

/// The factors an ablation variant keeps ([`Reward::factors`]): the
/// evaluator's step loop takes them once instead of matching the variant
/// at every term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RewardFactors {
    /// Any term at all (`false` for [`Reward::None`]).
    pub on: bool,
    /// VoM is a factor (else replaced by 1).
    pub vom: bool,
    /// CSI is a factor (else replaced by 1).
    pub csi: bool,
}

impl RewardFactors {
    /// One term `w * VoM * CSI` with the factors this variant drops replaced by 1.
    #[inline(always)]
    pub fn term(self, w: f32, vom: f32, csi: f32) -> f32 {
        let v = if self.vom { vom } else { 1.0 };
        let c = if self.csi { csi } else { 1.0 };
        if self.on {
            w * (v * c)
        } else {
            0.0
        }
    }
}

/// One term `w * VoM * CSI` of the cooperation reward, with the ablation
/// variant's factors replaced by 1 (SPEC section 9).
#[inline(always)]
pub fn reward_term(reward: Reward, w: f32, vom: f32, csi: f32) -> f32 {
    reward.factors().term(w, vom, csi)
}

/// The cooperation reward `C_i(s)` of one agent at one step.
///
/// `etd`/`relay` are `(VoM, CSI)` for the explorer and relay groups, `None`
/// when agent `i` has no active partner in that group (the term is then 0).
#[inline]
pub fn cooperation_reward(
    c: &Cooperation,
    etd: Option<(f32, f32)>,
    relay: Option<(f32, f32)>,
) -> f32 {
    let t = |w: f32, g: Option<(f32, f32)>| {
        g.map_or(0.0, |(vom, csi)| reward_term(c.reward, w, vom, csi))
    };
    t(c.w1, etd) + t(c.w2, relay)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_use_case_is_found_again_from_its_settings() {
        // SPEC section 14, written out: (w1, w2, role-based, UAVs relay,
        // global rendezvous) of each use case.
        let table = [
            (UseCase::BaselineA, 0.0, 0.0, false, false, false),
            (UseCase::BaselineB, 0.0, 0.0, false, false, true),
            (UseCase::BaselineC, 0.0, 0.0, false, false, true),
            (UseCase::Mug, 1.0, 0.0, false, true, false),
            (UseCase::StaticEntity, 0.0, 1.0, false, false, false),
            (UseCase::MobileEntity1, 0.3, 0.7, false, true, false),
            (UseCase::MobileEntity2, 0.3, 0.7, true, true, false),
        ];
        for (uc, w1, w2, role_based, uavs_relay, global) in table {
            let c = Cooperation {
                w1,
                w2,
                role_based,
                uavs_relay,
                global_rendezvous: global,
                // Free in every use case.
                n_meetings: 9,
                t_sys: 2.0,
                discount: 0.05,
                ..Cooperation::NONE
            };
            // Baseline B is the one with distance-only links.
            let distance = uc == UseCase::BaselineB;
            assert_eq!(UseCase::of(&c, distance), Some(uc), "{uc:?}");
        }
        // Links decide nothing without global rendezvous.
        let mug = UseCase::Mug.cooperation();
        assert_eq!(UseCase::of(&mug, true), Some(UseCase::Mug));
    }

    #[test]
    fn settings_of_no_use_case_are_none() {
        let weights = Cooperation {
            w1: 0.5,
            ..UseCase::Mug.cooperation()
        };
        assert_eq!(UseCase::of(&weights, false), None);
        let ablation = Cooperation {
            reward: Reward::Csi,
            ..UseCase::MobileEntity1.cooperation()
        };
        assert_eq!(UseCase::of(&ablation, false), None);
        let no_relay = Cooperation {
            uavs_relay: false,
            ..UseCase::Mug.cooperation()
        };
        assert_eq!(UseCase::of(&no_relay, false), None);
    }
}
