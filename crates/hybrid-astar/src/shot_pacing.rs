//! How often the search tries an analytic shot near the goal.
//!
//! Near the goal (within two turning radii) a shot is tried at every
//! expansion while the search draws nearer: an expansion nearer the goal
//! than any before starts the count again. Where the shots keep failing
//! without the search getting nearer, as in a room smaller than the
//! vehicle's turning circles, where the car must back and fill for
//! thousands of expansions, every further [`SearchConfig::shot_backoff`]
//! failures add one expansion to the wait between shots, up to
//! [`SearchConfig::analytic_interval`]. Once a path is in hand, shots are
//! tried at every expansion near the goal again: they look for a cheaper
//! one, and the path's cost already rules out most of their candidates.
//!
//! [`SearchConfig::shot_backoff`]: crate::SearchConfig::shot_backoff
//! [`SearchConfig::analytic_interval`]: crate::SearchConfig::analytic_interval

use kinopath_vehicle_model::Real;

/// The pacing of one search's shots near the goal.
#[derive(Clone, Debug)]
pub(crate) struct ShotPacing {
    /// Within this distance of the goal, m, shots are tried at every expansion
    /// but when backing off.
    near_m: Real,
    /// Failures per expansion of wait (0: never back off).
    backoff: usize,
    /// The longest wait, in expansions.
    longest_wait: usize,
    /// Shots near the goal that failed since the search last drew nearer.
    failures: usize,
    /// The first expansion that may try the next shot near the goal.
    next: usize,
    /// The nearest any expansion has come to the goal, m.
    closest_m: Real,
}

impl ShotPacing {
    /// Pacing within `near_m` of the goal, backing off by one expansion per
    /// `backoff` failures (0: never) up to waits of `longest_wait`.
    pub(crate) fn new(near_m: Real, backoff: usize, longest_wait: usize) -> Self {
        Self { near_m, backoff, longest_wait: longest_wait.max(1), failures: 0, next: 0, closest_m: Real::INFINITY }
    }

    /// Whether expansion number `expanded`, `distance_m` from the goal, tries
    /// a shot as one near the goal; `found`: the search has a path in hand.
    /// Every expansion is to be shown here, in order.
    pub(crate) fn near_shot(&mut self, expanded: usize, distance_m: Real, found: bool) -> bool {
        if distance_m < self.closest_m {
            self.closest_m = distance_m;
            self.failures = 0;
            self.next = 0;
        }
        distance_m < self.near_m && (found || self.backoff == 0 || expanded >= self.next)
    }

    /// A shot near the goal from expansion number `expanded`, tried with no
    /// path in hand, found nothing.
    pub(crate) fn failed(&mut self, expanded: usize) {
        if self.backoff == 0 {
            return;
        }
        self.failures += 1;
        let wait = (1 + self.failures / self.backoff).min(self.longest_wait);
        self.next = expanded.saturating_add(wait);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The expansions of `1..=n` that try a shot, every shot failing, all at
    /// `distance_m` from the goal.
    fn tried(pacing: &mut ShotPacing, n: usize, distance_m: Real) -> Vec<usize> {
        let mut tried = Vec::new();
        for e in 1..=n {
            if pacing.near_shot(e, distance_m, false) {
                pacing.failed(e);
                tried.push(e);
            }
        }
        tried
    }

    #[test]
    fn failing_shots_back_off_one_expansion_per_count_up_to_the_longest_wait() {
        let mut pacing = ShotPacing::new(10.0, 4, 3);
        // Every expansion for the first three failures; after the fourth,
        // every second, after the eighth every third, and no slower.
        let expected = vec![1, 2, 3, 4, 6, 8, 10, 12, 15, 18, 21, 24, 27, 30];
        assert_eq!(tried(&mut pacing, 30, 5.0), expected);
    }

    #[test]
    fn drawing_nearer_the_goal_starts_the_count_again() {
        let mut pacing = ShotPacing::new(10.0, 1, 10);
        assert_eq!(tried(&mut pacing, 6, 5.0), vec![1, 3, 6]);
        // Nearer than ever: the next expansion tries at once, and the count is back to 0.
        assert!(pacing.near_shot(7, 4.0, false));
        pacing.failed(7);
        assert!(!pacing.near_shot(8, 4.5, false));
        assert!(pacing.near_shot(9, 4.5, false));
    }

    #[test]
    fn with_a_path_in_hand_or_no_backoff_every_near_expansion_tries() {
        let mut pacing = ShotPacing::new(10.0, 1, 10);
        tried(&mut pacing, 20, 5.0);
        assert!((21..40).all(|e| pacing.near_shot(e, 5.0, true)));
        let mut never = ShotPacing::new(10.0, 0, 10);
        assert_eq!(tried(&mut never, 50, 5.0), (1..=50).collect::<Vec<_>>());
    }

    #[test]
    fn far_from_the_goal_no_shot_is_one_near_it() {
        let mut pacing = ShotPacing::new(10.0, 0, 10);
        assert!(!pacing.near_shot(1, 10.0, false));
        assert!(!pacing.near_shot(2, 50.0, true));
        assert!(pacing.near_shot(3, 9.99, false));
    }
}
