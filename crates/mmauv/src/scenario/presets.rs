//! Scenario presets: ordinary TOML files in `scenarios/`, embedded in the binary.

/// An embedded scenario.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// Name, as given on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// Every preset, in the order `mmauv presets` lists them.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "paper-nominal",
        summary: "Section 4, Figs. 2-4: exact model, no disturbance (the default)",
        toml: include_str!("../../../../scenarios/paper-nominal.toml"),
    },
    Preset {
        name: "paper-robustness",
        summary: "Section 4, Figs. 5-7: 5% model errors and a bounded disturbance",
        toml: include_str!("../../../../scenarios/paper-robustness.toml"),
    },
    Preset {
        name: "paper-robustness-tuned",
        summary: "Figs. 5-7 with backstepping gains tuned by `mmauv tune` for depth error and mass saturation",
        toml: include_str!("../../../../scenarios/paper-robustness-tuned.toml"),
    },
    Preset {
        name: "rigid-body-paper-servo",
        summary: "the paper's controller on the first-principles plant: the vehicle is lost",
        toml: include_str!("../../../../scenarios/rigid-body-paper-servo.toml"),
    },
    Preset {
        name: "rigid-body-nominal",
        summary: "nominal experiment on the first-principles plant, full point-mass law, 20 N servo",
        toml: include_str!("../../../../scenarios/rigid-body-nominal.toml"),
    },
    Preset {
        name: "rigid-body-robustness",
        summary: "robustness experiment on the first-principles plant, full point-mass law, 20 N servo",
        toml: include_str!("../../../../scenarios/rigid-body-robustness.toml"),
    },
];

/// The preset called `name`.
pub fn get(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// The names of all presets.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.name).collect()
}
