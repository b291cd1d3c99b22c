//! Metrics (SPEC section 6).
