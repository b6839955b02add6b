"""kinova_splat.robot"""
