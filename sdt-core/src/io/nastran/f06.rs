//! The `.f06` reader (SUPERELEMENTS.md sections 4.1 to 4.3).
