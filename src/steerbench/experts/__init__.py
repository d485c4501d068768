"""RLPD experts: training from demonstrations, checkpoint selection (pi*, pi_h), the expert bundle."""
