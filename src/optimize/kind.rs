//! Which optimizer: a name on the command line and in records, and its constructor.

use serde::{Deserialize, Serialize};

use super::optimizer::Optimizer;
use super::{anneal, dhc, genetic};

/// Which optimizer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OptimizerKind {
    /// Dynamic hill climbing (Yuret & de la Maza 1993), the paper's choice.
    Dhc,
    /// Simulated annealing.
    Sa,
    /// A genetic algorithm.
    Ga,
}

impl OptimizerKind {
    pub const ALL: [OptimizerKind; 3] = [OptimizerKind::Dhc, OptimizerKind::Sa, OptimizerKind::Ga];

    pub fn name(self) -> &'static str {
        match self {
            OptimizerKind::Dhc => "dhc",
            OptimizerKind::Sa => "sa",
            OptimizerKind::Ga => "ga",
        }
    }

    /// A seeded optimizer over `dims` parameters in [0, 1], with `budget` evaluations.
    pub fn create(self, dims: usize, budget: usize, seed: u64) -> Box<dyn Optimizer> {
        match self {
            OptimizerKind::Dhc => Box::new(dhc::Dhc::new(dims, budget, seed)),
            OptimizerKind::Sa => Box::new(anneal::Annealing::new(dims, budget, seed)),
            OptimizerKind::Ga => Box::new(genetic::Genetic::new(dims, budget, seed)),
        }
    }
}

impl std::fmt::Display for OptimizerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for OptimizerKind {
    type Err = String;

    fn from_str(s: &str) -> Result<OptimizerKind, String> {
        OptimizerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown optimizer '{s}' (expected dhc, sa or ga)"))
    }
}
