//! The presets: the scenario and campaign files of `scenarios/` and `campaigns/`, ordinary TOML
//! embedded in the binary. One registry below everything that reads them, so that a scenario's
//! messages can name a campaign preset (and the other way round) without either module
//! reaching up to the other.

/// An embedded scenario or campaign.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// Name, as given on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// The scenario presets (`scenarios/*.toml`), in the order `mmauv presets` lists them.
pub const SCENARIOS: &[Preset] = &[
    Preset {
        name: "paper-nominal",
        summary: "Section 4, Figs. 2-4: exact model, no disturbance (the default)",
        toml: include_str!("../../../scenarios/paper-nominal.toml"),
    },
    Preset {
        name: "paper-robustness",
        summary: "Section 4, Figs. 5-7: 5% model errors and a bounded disturbance",
        toml: include_str!("../../../scenarios/paper-robustness.toml"),
    },
    Preset {
        name: "paper-robustness-tuned",
        summary: "Figs. 5-7 with backstepping gains tuned by `mmauv tune` for depth error and mass saturation",
        toml: include_str!("../../../scenarios/paper-robustness-tuned.toml"),
    },
    Preset {
        name: "rigid-body-paper-servo",
        summary: "the paper's controller on the first-principles plant: the vehicle is lost",
        toml: include_str!("../../../scenarios/rigid-body-paper-servo.toml"),
    },
    Preset {
        name: "rigid-body-nominal",
        summary: "nominal experiment on the first-principles plant, full point-mass law, 20 N servo",
        toml: include_str!("../../../scenarios/rigid-body-nominal.toml"),
    },
    Preset {
        name: "rigid-body-robustness",
        summary: "robustness experiment on the first-principles plant, full point-mass law, 20 N servo",
        toml: include_str!("../../../scenarios/rigid-body-robustness.toml"),
    },
];

/// The campaign presets (`campaigns/*.toml`), listed after the scenarios.
pub const CAMPAIGNS: &[Preset] = &[
    Preset {
        name: "paper-robustness-mc",
        summary: "campaign: Figs. 5-7 with +-5% model errors and random disturbance phases, 1000 runs",
        toml: include_str!("../../../campaigns/paper-robustness-mc.toml"),
    },
    Preset {
        name: "paper-region-of-attraction",
        summary: "campaign: Remark 1's region of initial errors that converge, a grid over x(0), y(0), theta(0)",
        toml: include_str!("../../../campaigns/paper-region-of-attraction.toml"),
    },
    Preset {
        name: "rigid-body-robustness-mc",
        summary: "campaign: the robustness Monte Carlo on the first-principles plant with the full point-mass law",
        toml: include_str!("../../../campaigns/rigid-body-robustness-mc.toml"),
    },
    Preset {
        name: "paper-gain-sweep",
        summary: "campaign: tracking error and actuator use against k_e = k_z = k_s",
        toml: include_str!("../../../campaigns/paper-gain-sweep.toml"),
    },
];

/// The scenario preset called `name`.
pub fn scenario(name: &str) -> Option<&'static Preset> {
    SCENARIOS.iter().find(|p| p.name == name)
}

/// The campaign preset called `name`.
pub fn campaign(name: &str) -> Option<&'static Preset> {
    CAMPAIGNS.iter().find(|p| p.name == name)
}

/// The names of the scenario presets.
pub fn scenario_names() -> Vec<&'static str> {
    SCENARIOS.iter().map(|p| p.name).collect()
}

/// The names of the campaign presets.
pub fn campaign_names() -> Vec<&'static str> {
    CAMPAIGNS.iter().map(|p| p.name).collect()
}
