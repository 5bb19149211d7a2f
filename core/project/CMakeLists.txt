# core/project: filled in by the learning-core work (DESIGN.md §1)
