"""The manipulation task generator (thesis Fig. 4.5): hand motions with velocity/force scaling
(sec. 6.3) and the additional support contact (add contact, sec. 6.4)."""
