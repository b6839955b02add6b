"""kinova_splat.cbf"""
