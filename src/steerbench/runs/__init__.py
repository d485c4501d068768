"""The interactive loop shared by every learning algorithm: who acts (``mixture``), what a learner
is (``learner``), the loop itself (``loop``), evaluation and checkpoints."""
