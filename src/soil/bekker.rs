//! The analytical Bekker/Janosi model with side slip (paper section 5).
