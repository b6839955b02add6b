"""kinova_splat.nbv"""
