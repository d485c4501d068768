"""One function per figure; each reads tidy tables only."""
