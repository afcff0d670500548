//! Mission (placeholder).
