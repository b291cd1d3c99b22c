//! Run ids on the command line: `--controllers` parsed through the
//! controller registry (`controller_core::registry`), the default lists
//! and the help text written from it.

use std::fmt;

use plant_sim::{parse_run_ids, RunId};

use crate::firmware;
use controller_core::Registry;

/// A `--controllers` list: known run ids, none twice.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunList(pub Vec<RunId>);

impl RunList {
    /// Parses a comma-separated list of the project's registry (clap's
    /// `value_parser`).
    pub fn parse(s: &str) -> Result<RunList, String> {
        parse_run_ids(Registry::STANDARD, s).map(RunList)
    }

    /// The paper's controllers (the OFASTSMC variants and AGITSMC): `sil`'s
    /// and `hil`'s default.
    pub fn paper() -> RunList {
        RunList(
            RunId::ALL
                .into_iter()
                .filter(|id| id.kind().is_paper())
                .collect(),
        )
    }

    /// The runs the firmware carries: `pil`'s default.
    pub fn firmware() -> RunList {
        RunList(firmware::carried(Registry::STANDARD).collect())
    }
}

impl fmt::Display for RunList {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, id) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            f.write_str(id.as_str())?;
        }
        Ok(())
    }
}

/// A run id the firmware carries (`qemu --controller`).
pub fn firmware_run(s: &str) -> Result<RunId, String> {
    let id = Registry::STANDARD.find(s).map_err(|e| e.to_string())?;
    firmware::carried(Registry::STANDARD)
        .find(|&c| c == id)
        .ok_or_else(|| format!("{id}: the firmware does not carry this controller"))
}

/// The help of a `--controllers` option: what it is, then every run id of
/// `ids` with its description.
pub fn help(what: &str, ids: impl IntoIterator<Item = RunId>) -> String {
    let mut s = format!("{what}:");
    for id in ids {
        s.push_str(&format!("\n  {}: {}", id.as_str(), id.description()));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{hil, sil, Scalar};
    use controller_core::registry::{Entry, Kind};
    use controller_core::{ControlLaw, ObserverKind};
    use hil_bridge::ControllerId;

    /// A run that is not in the project's registry: the digital law with the
    /// paper's observer, under a protocol id docs/protocol.md does not use.
    static DUMMY: Entry = Entry {
        run_id: "test-digital-paper-observer",
        protocol_id: 200,
        kind: Kind::Ofastsmc {
            law: ControlLaw::Digital,
            observer: ObserverKind::Paper,
        },
        description: "a test-only entry",
    };

    /// The project's registry with [`DUMMY`] appended.
    static EXTENDED_IDS: [RunId; RunId::ALL.len() + 1] = {
        let mut ids = [RunId::new(&DUMMY); RunId::ALL.len() + 1];
        let mut i = 0;
        while i < RunId::ALL.len() {
            ids[i] = RunId::ALL[i];
            i += 1;
        }
        ids
    };
    const EXTENDED: Registry = Registry::new(&EXTENDED_IDS);

    /// A scratch directory with the paper scenario cut to 0.2 s.
    fn scratch(name: &str) -> (std::path::PathBuf, std::path::PathBuf) {
        let dir = std::env::temp_dir().join(format!("run-ids-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch dir");
        let paper = sil::workspace_root().join("scenarios/paper.toml");
        let text = std::fs::read_to_string(paper).expect("paper.toml");
        let short = text.replace("duration = 10.0", "duration = 0.2");
        assert_ne!(short, text, "paper.toml's duration moved");
        let scenario = dir.join("short.toml");
        std::fs::write(&scenario, short).expect("write scenario");
        (dir, scenario)
    }

    /// One more entry in the table is all a new run needs: the run-id
    /// parser knows it, `sil` and `hil` (in memory) run it and write its
    /// log, the hil device is configured with its protocol id, and the
    /// firmware's table (firmware/src/controllers.rs, compiled here)
    /// carries and builds it.
    #[test]
    fn an_added_registry_entry_reaches_sil_hil_and_the_firmware_table() {
        let dummy = RunId::new(&DUMMY);
        let ids = parse_run_ids(EXTENDED, "agitsmc, test-digital-paper-observer").expect("parse");
        assert_eq!(ids, [RunId::AGITSMC, dummy]);
        assert!(RunList::parse("test-digital-paper-observer").is_err());

        let (dir, scenario) = scratch("dummy");
        let opts = |scalar, out: &str| sil::Options {
            scenario: scenario.clone(),
            controllers: vec![dummy],
            scalar,
            out: dir.join(out),
        };
        sil::main(&opts(Scalar::F32, "sil")).expect("sil");
        let mut bridge = hil::Bridge::new(
            hil::TransportSpec::Mem,
            0.0,
            1,
            None,
            hil::DEFAULT_MAX_MISSING,
        )
        .expect("bridge");
        hil::main(&opts(Scalar::F32, "hil"), &mut bridge).expect("hil");
        let log = |out: &str| {
            std::fs::read(dir.join(out).join("test-digital-paper-observer.csv")).expect("log")
        };
        let direct = log("sil");
        assert!(direct.len() > 1000, "a log of 200 samples");
        // The same f32 controller over the link: the same log, bit for bit.
        assert_eq!(log("hil"), direct);
        let metrics = std::fs::read_to_string(dir.join("sil/metrics.json")).expect("metrics");
        assert!(metrics.contains("\"test-digital-paper-observer\""));

        assert!(firmware::carried(EXTENDED).any(|id| id == dummy));
        assert!(!firmware::carried(Registry::STANDARD).any(|id| id == dummy));
        assert_eq!(
            firmware::controller_id_in(EXTENDED, "test-digital-paper-observer"),
            Some(ControllerId(200))
        );
        assert!(matches!(
            firmware::FirmwareController::build_run(
                dummy,
                firmware::PAPER_TS_US,
                controller_core::board::Board::ideal()
            ),
            Some(Ok(firmware::FirmwareController::Ofastsmc(_)))
        ));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_default_lists_come_from_the_registry() {
        assert_eq!(
            RunList::paper().to_string(),
            "ofastsmc-paper,ofastsmc-corrected,ofastsmc-eso,ofastsmc-digital,agitsmc"
        );
        assert_eq!(RunList::firmware(), RunList::paper());
        assert_eq!(
            RunList::parse(&RunList::paper().to_string()),
            Ok(RunList::paper())
        );
        assert!(firmware_run("pid").is_err());
        assert_eq!(firmware_run("agitsmc"), Ok(RunId::AGITSMC));
        let help = help("ids", RunId::ALL);
        assert!(help.contains("\n  sta: super-twisting algorithm"), "{help}");
    }
}
