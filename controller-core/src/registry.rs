//! The controller registry: every run id the project knows, once.
//!
//! One table ([`RunId::ALL`], written by one `registry!` invocation below)
//! gives each run its id as written on the command line and in file names
//! (`ofastsmc-digital`), its protocol controller id (the `Configure` field
//! of docs/protocol.md section 7.3; these never change), what it builds
//! ([`Kind`]: the controller type with its law and observer) and a one-line
//! description. The simulator (`plant-sim`), the host tasks (`xtask`: `sil`,
//! `hil`, `pil`, the argument parser), the bridge's tests and the firmware
//! all read it; adding a run of an existing controller type is one entry,
//! a new controller type is one entry and one [`Kind`] (plus its parameter
//! section in the simulator's scenario and, if the firmware carries it, its
//! arm in the firmware's controller enum).
//!
//! The table is data: `no_std`, `const`, no allocation. Lookups go through a
//! [`Registry`], a slice of run ids, so that a test can run the same code
//! on a table with one more entry ([`Registry::new`]).

use core::fmt;

use crate::{ControlLaw, ObserverKind};

/// What a run builds: the controller type, with the OFASTSMC law and
/// observer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Kind {
    /// OFASTSMC with this law and observer.
    Ofastsmc {
        /// The control law.
        law: ControlLaw,
        /// The disturbance observer.
        observer: ObserverKind,
    },
    /// AGITSMC (reconstruction of the paper's baseline).
    Agitsmc,
    /// PID with gravity compensation (textbook baseline).
    Pid,
    /// Computed-torque control (textbook baseline).
    ComputedTorque,
    /// Boundary-layer sliding mode control (textbook baseline).
    Smc,
    /// Super-twisting algorithm (textbook baseline).
    Sta,
}

impl Kind {
    /// `true` for the controllers of the paper: OFASTSMC and AGITSMC.
    pub const fn is_paper(self) -> bool {
        matches!(self, Kind::Ofastsmc { .. } | Kind::Agitsmc)
    }
}

/// One row of the registry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Entry {
    /// The run id (command line, file names, reports), e.g. `ofastsmc-digital`.
    pub run_id: &'static str,
    /// The protocol controller id (docs/protocol.md section 7.3).
    pub protocol_id: u8,
    /// What the run builds.
    pub kind: Kind,
    /// One line for help texts.
    pub description: &'static str,
}

/// A run: a reference to its registry [`Entry`]. Two run ids are equal
/// when their run id strings are.
#[derive(Clone, Copy)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RunId(&'static Entry);

impl RunId {
    /// The run of `entry` (for a table other than [`RunId::ALL`], e.g. a
    /// test's).
    pub const fn new(entry: &'static Entry) -> RunId {
        RunId(entry)
    }

    /// Its registry entry.
    pub const fn entry(self) -> &'static Entry {
        self.0
    }

    /// The id as written on the command line and in file names.
    pub const fn as_str(self) -> &'static str {
        self.0.run_id
    }

    /// The protocol controller id (docs/protocol.md section 7.3).
    pub const fn protocol_id(self) -> u8 {
        self.0.protocol_id
    }

    /// What the run builds.
    pub const fn kind(self) -> Kind {
        self.0.kind
    }

    /// One line for help texts.
    pub const fn description(self) -> &'static str {
        self.0.description
    }

    /// The OFASTSMC law and observer of this run (`None` for the others).
    pub const fn ofastsmc_variant(self) -> Option<(ControlLaw, ObserverKind)> {
        match self.0.kind {
            Kind::Ofastsmc { law, observer } => Some((law, observer)),
            _ => None,
        }
    }

    /// `true` for the OFASTSMC variants.
    pub const fn is_ofastsmc(self) -> bool {
        matches!(self.0.kind, Kind::Ofastsmc { .. })
    }

    /// `true` when the controller reports a disturbance estimate: the
    /// OFASTSMC variants, and the STA (its integral term, `-H z`).
    pub const fn has_observer(self) -> bool {
        matches!(self.0.kind, Kind::Ofastsmc { .. } | Kind::Sta)
    }
}

impl PartialEq for RunId {
    fn eq(&self, other: &Self) -> bool {
        self.as_str() == other.as_str()
    }
}

impl Eq for RunId {}

impl core::hash::Hash for RunId {
    fn hash<H: core::hash::Hasher>(&self, state: &mut H) {
        self.as_str().hash(state);
    }
}

impl fmt::Debug for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "RunId({})", self.as_str())
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Writes the table: the named constants of [`RunId`] and [`RunId::ALL`]
/// from one list, so that an entry is written once.
macro_rules! registry {
    ($($(#[$doc:meta])* $name:ident = $run_id:literal, $protocol_id:literal, $kind:expr, $description:literal;)+) => {
        impl RunId {
            $(
                $(#[$doc])*
                pub const $name: RunId = RunId(&Entry {
                    run_id: $run_id,
                    protocol_id: $protocol_id,
                    kind: $kind,
                    description: $description,
                });
            )+

            /// Every run id, in report order.
            pub const ALL: [RunId; [$($protocol_id),+].len()] = [$(RunId::$name),+];
        }
    };
}

registry! {
    /// OFASTSMC, printed law (9), paper observer (7).
    OFASTSMC_PAPER = "ofastsmc-paper", 1,
        Kind::Ofastsmc { law: ControlLaw::Paper, observer: ObserverKind::Paper },
        "OFASTSMC: the printed law (9) and observer (7)";
    /// OFASTSMC, corrected equivalent control, paper observer (7).
    OFASTSMC_CORRECTED = "ofastsmc-corrected", 2,
        Kind::Ofastsmc { law: ControlLaw::Corrected, observer: ObserverKind::Paper },
        "OFASTSMC with the equivalent control (20)-(22) need, observer (7)";
    /// OFASTSMC, printed law (9), with the finite-time ESO instead of (7).
    OFASTSMC_ESO = "ofastsmc-eso", 3,
        Kind::Ofastsmc { law: ControlLaw::Paper, observer: ObserverKind::Eso },
        "OFASTSMC: the printed law (9) with the finite-time ESO";
    /// OFASTSMC designed for the sampled loop, with the ESO.
    OFASTSMC_DIGITAL = "ofastsmc-digital", 4,
        Kind::Ofastsmc { law: ControlLaw::Digital, observer: ObserverKind::Eso },
        "OFASTSMC designed for the sampled loop, with the ESO";
    /// AGITSMC (reconstruction).
    AGITSMC = "agitsmc", 5, Kind::Agitsmc,
        "AGITSMC: reconstruction of the paper's baseline";
    /// PID with gravity compensation (baseline).
    PID = "pid", 6, Kind::Pid, "PID with gravity compensation (textbook baseline)";
    /// Computed-torque control (baseline).
    COMPUTED_TORQUE = "computed-torque", 7, Kind::ComputedTorque,
        "computed-torque control (textbook baseline)";
    /// Classic boundary-layer sliding mode control (baseline).
    SMC = "smc", 8, Kind::Smc, "boundary-layer sliding mode control (textbook baseline)";
    /// Super-twisting algorithm (baseline).
    STA = "sta", 9, Kind::Sta, "super-twisting algorithm (textbook baseline)";
}

/// A run id that is not in the registry: prints the known ones.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct UnknownRunId<'a> {
    /// The id asked for.
    pub asked: &'a str,
    /// The registry asked.
    pub registry: Registry,
}

impl fmt::Display for UnknownRunId<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown controller `{}`; known: ", self.asked)?;
        for (i, id) in self.registry.ids().iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(id.as_str())?;
        }
        Ok(())
    }
}

/// A table of run ids to look up in: [`Registry::STANDARD`] (the project's,
/// [`RunId::ALL`]) or a test's.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Registry {
    ids: &'static [RunId],
}

impl Registry {
    /// The project's registry: [`RunId::ALL`].
    pub const STANDARD: Registry = Registry::new(&RunId::ALL);

    /// A registry of `ids`. Panics (at compile time when used in a
    /// `const`) if two share a run id or a protocol id.
    pub const fn new(ids: &'static [RunId]) -> Registry {
        let mut i = 0;
        while i < ids.len() {
            let mut j = i + 1;
            while j < ids.len() {
                assert!(
                    ids[i].protocol_id() != ids[j].protocol_id(),
                    "two runs share a protocol id"
                );
                assert!(
                    !str_eq(ids[i].as_str(), ids[j].as_str()),
                    "two runs share a run id"
                );
                j += 1;
            }
            i += 1;
        }
        Registry { ids }
    }

    /// Its run ids, in report order.
    pub const fn ids(self) -> &'static [RunId] {
        self.ids
    }

    /// The run of `run_id`.
    pub fn find(self, run_id: &str) -> Result<RunId, UnknownRunId<'_>> {
        self.ids
            .iter()
            .copied()
            .find(|id| id.as_str() == run_id)
            .ok_or(UnknownRunId {
                asked: run_id,
                registry: self,
            })
    }

    /// The run of protocol controller id `protocol_id`.
    pub fn by_protocol_id(self, protocol_id: u8) -> Option<RunId> {
        self.ids
            .iter()
            .copied()
            .find(|id| id.protocol_id() == protocol_id)
    }
}

/// `a == b` in a `const fn`.
const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    // The standard table checked at compile time: a duplicate fails the
    // build. (hil-bridge's tests compare the protocol ids with
    // docs/protocol.md.)
    const _: Registry = Registry::STANDARD;

    #[test]
    fn lookups_find_every_entry_and_name_the_known_ones_otherwise() {
        extern crate std;
        use std::string::ToString;
        let r = Registry::STANDARD;
        for id in RunId::ALL {
            assert_eq!(r.find(id.as_str()).ok(), Some(id));
            assert_eq!(r.by_protocol_id(id.protocol_id()), Some(id));
        }
        assert_eq!(r.by_protocol_id(0), None);
        let e = r.find("ofastsmc").unwrap_err().to_string();
        assert!(e.starts_with("unknown controller `ofastsmc`; known: ofastsmc-paper, "));
        assert!(e.ends_with(", sta"), "{e}");
    }

    #[test]
    #[should_panic(expected = "share a protocol id")]
    fn a_table_with_a_duplicate_protocol_id_is_refused() {
        static DUP: Entry = Entry {
            run_id: "dup",
            protocol_id: 5,
            kind: Kind::Agitsmc,
            description: "",
        };
        static IDS: [RunId; 2] = [RunId::AGITSMC, RunId::new(&DUP)];
        let _ = Registry::new(&IDS);
    }
}
