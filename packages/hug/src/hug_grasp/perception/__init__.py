"""What a frame shows of the world, from its points: the support plane under the clicked
object, and the object as observed."""
