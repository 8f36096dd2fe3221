//! Which runs of a sweep share a batch of the analytic plant: runs whose plants batch together
//! ([`GroupKey`]), taken a window of cases at a time and, inside the window, controller by
//! controller, so that a batch holds runs of one law (the same law's code for every lane in a
//! row was measurably faster than batches that alternated the two laws: docs/performance.md)
//! while the cases still finish nearly in order (an interrupted sweep
//! keeps whole cases but the last window's).

use control::AnalyticBatch;

use crate::plant_kind::PlantKind;
use crate::sweep::setting::CaseSetup;

/// What runs of a batch must share: a plant that batches (the analytic plant on a model with a
/// fixed-size kernel: a closed form or the chain kernel), the model's structure (its inertial
/// constants may differ: a payload, an inertia error), the control period and the RK4 step.
pub(crate) struct GroupKey {
    batch: AnalyticBatch,
    control_period: f64,
    step: f64,
}

impl GroupKey {
    /// The key of a case's runs, or `None` when they run alone.
    pub(crate) fn of(plant: PlantKind, setup: &CaseSetup, lanes: usize) -> Option<GroupKey> {
        if plant != PlantKind::Analytic || lanes < 2 {
            return None;
        }
        let control_period = setup.scenario.config.control_period;
        let step = plant.step(&setup.scenario.plants).min(control_period);
        let batch = AnalyticBatch::new(&setup.plant_model, step, lanes).ok()?;
        Some(GroupKey {
            batch,
            control_period,
            step,
        })
    }
}

/// Keys of runs that may share a batch.
pub(crate) trait BatchKey {
    /// Whether runs under `self` and under `other` can run in one batch.
    fn matches(&self, other: &Self) -> bool;
}

impl BatchKey for GroupKey {
    fn matches(&self, other: &GroupKey) -> bool {
        self.control_period.to_bits() == other.control_period.to_bits()
            && self.step.to_bits() == other.step.to_bits()
            && self.batch.lanes() == other.batch.lanes()
            && self.batch.same_structure(&other.batch)
    }
}

/// Builds the groups of jobs (indices into the sweep's job list) that run as one batch, from
/// jobs given case by case: [`Batching::case`] for each new case, then [`Batching::job`] for
/// each of its controllers. Every job lands in exactly one group; a group of one runs alone.
pub(crate) struct Batching<K = GroupKey> {
    lanes: usize,
    /// The window's cases' keys (`None`: the case runs alone), at most `lanes` of them.
    keys: Vec<Option<K>>,
    /// The window's jobs: (job index, controller index, index into `keys`).
    jobs: Vec<(usize, usize, usize)>,
    groups: Vec<Vec<usize>>,
}

impl<K: BatchKey> Batching<K> {
    /// Groups of at most `lanes` jobs (1: every job alone).
    pub(crate) fn new(lanes: usize) -> Self {
        Self {
            lanes: lanes.max(1),
            keys: Vec::new(),
            jobs: Vec::new(),
            groups: Vec::new(),
        }
    }

    /// A new case whose runs batch under `key` (`None`: each runs alone); the jobs that follow
    /// are its runs.
    pub(crate) fn case(&mut self, key: Option<K>) {
        if self.keys.len() == self.lanes {
            self.flush();
        }
        self.keys.push(key);
    }

    /// Job `job` runs controller `law` on the last case given.
    pub(crate) fn job(&mut self, job: usize, law: usize) {
        match self.keys.len().checked_sub(1) {
            Some(case) => self.jobs.push((job, law, case)),
            // A job before any case: a group of its own.
            None => self.groups.push(vec![job]),
        }
    }

    /// The groups, in the order they should run.
    pub(crate) fn finish(mut self) -> Vec<Vec<usize>> {
        self.flush();
        self.groups
    }

    /// Closes the window: its jobs controller by controller (the window's order otherwise),
    /// each joining the open group when its key matches the group's and the group has room.
    fn flush(&mut self) {
        self.jobs.sort_by_key(|&(_, law, _)| law);
        let mut open: Option<usize> = None;
        for &(job, _, case) in &self.jobs {
            let key = self.keys[case].as_ref();
            let joins = match (key, open.and_then(|o| self.keys[o].as_ref())) {
                (Some(key), Some(open)) => open.matches(key),
                _ => false,
            };
            match self.groups.last_mut() {
                Some(group) if joins && group.len() < self.lanes => group.push(job),
                _ => {
                    self.groups.push(vec![job]);
                    open = key.map(|_| case);
                }
            }
        }
        self.jobs.clear();
        self.keys.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A key that batches with keys of the same value.
    #[derive(Clone, Copy)]
    struct Key(u8);

    impl BatchKey for Key {
        fn matches(&self, other: &Key) -> bool {
            self.0 == other.0
        }
    }

    /// Groups of `cases` (their keys, each with `laws` controllers, jobs case by case).
    fn groups(cases: &[Option<Key>], laws: usize, lanes: usize) -> Vec<Vec<usize>> {
        let mut b = Batching::new(lanes);
        for (c, key) in cases.iter().enumerate() {
            b.case(*key);
            for law in 0..laws {
                b.job(c * laws + law, law);
            }
        }
        b.finish()
    }

    #[test]
    fn a_batch_holds_runs_of_one_controller_over_consecutive_cases() {
        // 8 cases x 2 laws, job k = (case k / 2, law k % 2).
        let g = groups(&[Some(Key(0)); 8], 2, 4);
        assert_eq!(
            g,
            [
                vec![0, 2, 4, 6],
                vec![1, 3, 5, 7],
                vec![8, 10, 12, 14],
                vec![9, 11, 13, 15],
            ]
        );
    }

    #[test]
    fn every_job_lands_once_and_only_matching_keys_share_a_batch() {
        let keys = [
            Some(Key(0)),
            None,
            Some(Key(1)),
            Some(Key(0)),
            Some(Key(0)),
            Some(Key(1)),
            None,
        ];
        for lanes in 1..=4 {
            for laws in 1..=3 {
                let g = groups(&keys, laws, lanes);
                let mut all: Vec<usize> = g.iter().flatten().copied().collect();
                all.sort_unstable();
                assert_eq!(all, (0..keys.len() * laws).collect::<Vec<_>>());
                for group in &g {
                    assert!(group.len() <= lanes);
                    if group.len() > 1 {
                        let key = |job: usize| keys[job / laws].map(|k| k.0);
                        assert!(key(group[0]).is_some());
                        assert!(group.iter().all(|&j| key(j) == key(group[0])), "{group:?}");
                    }
                }
            }
        }
    }

    /// (Runs of two controllers share a batch when no controller fills one.)
    #[test]
    fn a_job_before_any_case_runs_alone() {
        let mut b: Batching<Key> = Batching::new(4);
        b.job(0, 0);
        b.case(Some(Key(0)));
        b.job(1, 0);
        b.job(2, 1);
        assert_eq!(b.finish(), [vec![0], vec![1, 2]]);
    }
}
