"""kinova_splat.experiments"""
