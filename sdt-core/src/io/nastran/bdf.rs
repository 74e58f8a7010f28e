//! The `.bdf` reader (SUPERELEMENTS.md section 4.4).
