"""kinova_splat.viz"""
