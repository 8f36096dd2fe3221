//! The paper's published figures, to set beside this project's results.

/// Table I of the paper: position-tracking RMSE per joint, degrees, for the proposed law (6)
/// and SFSSMC of the paper's reference \[3\].
pub const PAPER_TABLE_I: [(&str, [f64; 3]); 2] = [
    ("proposed", [0.7582, 0.6337, 0.7118]),
    ("sfssmc", [1.0513, 0.9398, 0.9436]),
];
