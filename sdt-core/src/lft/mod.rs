//! LFT models (in progress).
