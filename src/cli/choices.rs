//! The command line's names for the library's choices (`--algorithm`, `--heuristic`,
//! `--strategy`): clap's value enums live here, so that the library does not depend on the
//! CLI's parser, and their help is written for a terminal.

use crate::abstraction::pipeline::Strategy;
use crate::plan::{Algorithm, HeuristicKind};

/// `--algorithm`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AlgorithmArg {
    /// Labeled RTDP (mGPT's default)
    Lrtdp,
    /// Improved LAO*
    Ilao,
    /// Determinise (all outcomes) and replan, FF-Replan style
    Replan,
}

impl From<AlgorithmArg> for Algorithm {
    fn from(a: AlgorithmArg) -> Algorithm {
        match a {
            AlgorithmArg::Lrtdp => Algorithm::Lrtdp,
            AlgorithmArg::Ilao => Algorithm::Ilao,
            AlgorithmArg::Replan => Algorithm::Replan,
        }
    }
}

/// `--heuristic`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum HeuristicArg {
    /// 0 everywhere (blind search; dead ends are still those with no applicable action)
    Zero,
    /// The cost of the most expensive goal atom (admissible)
    Max,
    /// The sum of the goal atoms' costs
    Add,
    /// The cost of a relaxed plan (FF)
    Ff,
}

impl From<HeuristicArg> for HeuristicKind {
    fn from(h: HeuristicArg) -> HeuristicKind {
        match h {
            HeuristicArg::Zero => HeuristicKind::Zero,
            HeuristicArg::Max => HeuristicKind::Max,
            HeuristicArg::Add => HeuristicKind::Add,
            HeuristicArg::Ff => HeuristicKind::Ff,
        }
    }
}

/// `--strategy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum StrategyArg {
    /// A uniform choice among the options that can start, in batches until the goal is
    /// reached: the reference's exploration
    Uniform,
    /// Novelty-seeking: return to rarely seen cells of the observed state, in batches until
    /// the goal is reached
    Novelty,
    /// Uniform; when none of its batches reached the goal, novelty-seeking instead (its
    /// experience replaces the uniform one). A compile also turns to novelty-seeking when the
    /// model learned from the uniform experience has no goal or cannot reach it; `tsc
    /// explore`, which learns nothing, writes the uniform one then
    #[default]
    Auto,
}

impl From<StrategyArg> for Strategy {
    fn from(s: StrategyArg) -> Strategy {
        match s {
            StrategyArg::Uniform => Strategy::Uniform,
            StrategyArg::Novelty => Strategy::Novelty,
            StrategyArg::Auto => Strategy::Auto,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    /// Every library choice has its command-line name, and the names are the library's own
    /// (`Algorithm::name`, `HeuristicKind::name`): the reports print the latter.
    #[test]
    fn every_choice_maps_to_the_library_value_of_its_name() {
        for a in AlgorithmArg::value_variants() {
            let name = a.to_possible_value().map(|v| v.get_name().to_string());
            assert_eq!(name.as_deref(), Some(Algorithm::from(*a).name()));
        }
        for h in HeuristicArg::value_variants() {
            let name = h.to_possible_value().map(|v| v.get_name().to_string());
            assert_eq!(name.as_deref(), Some(HeuristicKind::from(*h).name()));
        }
        let strategies: Vec<Strategy> = StrategyArg::value_variants()
            .iter()
            .map(|&s| s.into())
            .collect();
        assert_eq!(
            strategies,
            vec![Strategy::Uniform, Strategy::Novelty, Strategy::Auto]
        );
        assert_eq!(Strategy::from(StrategyArg::default()), Strategy::default());
    }
}
