//! Option discovery (the seed paper's Algorithm 1): options o(p, t) found by curiosity.
