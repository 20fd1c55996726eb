"""A learned label stage for the recognizer, and the leave-one-performer-out harness that chooses its settings (beyond the paper)."""
