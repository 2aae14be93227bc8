"""Stage 6 — analyses of the assembled system: static, modal (complex, left/right), Campbell."""
