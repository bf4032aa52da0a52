//! Undo and redo of a value (the Measurements section's model): a plain struct, so its rules
//! are tested natively.

#[derive(Clone, Debug, Default, PartialEq)]
pub struct History<T> {
    undo: Vec<T>,
    redo: Vec<T>,
}

impl<T> History<T> {
    /// The value changed from `old`: it can be undone; what was undone can no longer be redone.
    pub fn changed(&mut self, old: T) {
        self.undo.push(old);
        self.redo.clear();
    }
    /// The value to go back to from `current`, if any (`current` can then be redone).
    pub fn undo(&mut self, current: T) -> Option<T> {
        let prev = self.undo.pop()?;
        self.redo.push(current);
        Some(prev)
    }
    /// The value to go forward to from `current`, if any (`current` can then be undone).
    pub fn redo(&mut self, current: T) -> Option<T> {
        let next = self.redo.pop()?;
        self.undo.push(current);
        Some(next)
    }
    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
    }
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::History;

    #[test]
    fn undo_and_redo_walk_the_changes_back_and_forth() {
        let mut h = History::default();
        let mut model = "paper".to_string();
        for next in ["paper,stribeck", "paper,stribeck,backlash"] {
            h.changed(std::mem::replace(&mut model, next.into()));
        }
        model = h.undo(model).unwrap();
        assert_eq!(model, "paper,stribeck");
        model = h.undo(model).unwrap();
        assert_eq!(model, "paper");
        assert!(h.undo(model.clone()).is_none() && !h.can_undo());
        model = h.redo(model).unwrap();
        assert_eq!(model, "paper,stribeck");
        // A new change after an undo drops what could have been redone.
        h.changed(std::mem::replace(&mut model, "paper,delay".into()));
        assert!(!h.can_redo() && h.redo(model.clone()).is_none());
        assert_eq!(h.undo(model).unwrap(), "paper,stribeck");
    }
}
