"""MuJoCo indoor sites for coplan: a seeded site generator and its offscreen renderer."""
